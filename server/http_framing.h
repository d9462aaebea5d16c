// The request framing the service owns (RFC 9112 sections 2-7), before cpp-httplib sees a byte:
// the request head is read and checked here against fixed limits, and the body's extent is
// decided here (Content-Length or chunked), so that no byte of a body is ever parsed as a
// request and no request is parsed by two parsers that disagree. Plain functions over bytes, no
// sockets (fuzzed by tests/fuzz/fuzz_http.cpp).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace mds {

struct HeadLimits {
  std::size_t max_request_line = 8 * 1024;  // 414 past it
  std::size_t max_header_line = 8 * 1024;   // 431 past it
  std::size_t max_headers = 100;            // 431 past it
  std::size_t max_head_bytes = 64 * 1024;   // request line and headers together; 431 past it
};

enum class BodyFraming { kNone, kLength, kChunked };

struct RequestHead {
  std::string method, target, version;
  BodyFraming framing = BodyFraming::kNone;
  uint64_t content_length = 0;  // with kLength
  std::size_t skipped = 0;      // empty lines before the request line (RFC 9112 section 2.2)
  std::size_t head_bytes = 0;   // request line and headers through the blank line, after `skipped`
};

// Why a head is refused: the status (400, 408, 414, 415, 431, 501, 505) and what to fix.
struct HeadRefusal {
  int status = 400;
  std::string detail;
};

enum class HeadParse { kIncomplete, kComplete, kRefused };

// Reads one request head from the start of `bytes`. kIncomplete: more bytes are needed and
// none seen so far breaks a rule or a limit. Strict where parsers are known to disagree: CRLF
// line ends only, no whitespace before a colon, no obs-fold, no control bytes; exactly one Host
// in HTTP/1.1; Content-Length digits only, equal when repeated, never beside Transfer-Encoding;
// Transfer-Encoding "chunked" only; Content-Encoding identity, gzip or deflate.
HeadParse parse_request_head(std::string_view bytes, const HeadLimits& limits, RequestHead& head,
                             HeadRefusal& refusal);

// Follows a chunked body (RFC 9112 section 7.1) as its bytes pass by, to know where it ends
// and to refuse sizes that are not hex digits or would overflow, before anything else parses
// them. Chunk extensions are allowed; trailer fields are refused (cpp-httplib reads none).
class ChunkedBodyChecker {
 public:
  // Looks at up to `n` bytes; returns how many belong to the body (all, unless it ended or
  // broke in them).
  std::size_t feed(const char* data, std::size_t n);
  bool done() const { return state_ == State::kDone; }
  bool failed() const { return state_ == State::kFailed; }
  const std::string& error() const { return error_; }

 private:
  enum class State { kSizeLine, kData, kDataEnd, kLastLine, kDone, kFailed };
  void fail(std::string why);
  bool end_size_line();

  State state_ = State::kSizeLine;
  std::string line_;        // the size line (or the final line) so far
  uint64_t data_left_ = 0;  // of the current chunk
  std::size_t crlf_seen_ = 0;
  std::string error_;
};

}  // namespace mds
