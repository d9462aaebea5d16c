#include "http_framing.h"

#include <algorithm>
#include <cctype>
#include <vector>

namespace mds {

namespace {

bool is_token_char(unsigned char c) {
  return std::isalnum(c) ||
         std::string_view("!#$%&'*+-.^_`|~").find(static_cast<char>(c)) != std::string_view::npos;
}
// Field values: HTAB, SP, visible ASCII and obs-text (RFC 9110 section 5.5); no other control byte.
bool is_value_char(unsigned char c) { return c == '\t' || (c >= 0x20 && c != 0x7f); }

std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(), [](unsigned char c) { return std::tolower(c); });
  return out;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

// What an unfinished line may already tell: a bare LF, or a byte no line may hold.
bool bad_partial_line(std::string_view partial, bool request_line) {
  for (std::size_t i = 0; i < partial.size(); ++i) {
    const unsigned char c = partial[i];
    if (c == '\r' && i + 1 < partial.size()) return true;  // CR not followed by LF
    if (c == '\n') return true;
    if (c != '\r' && !(request_line ? (c >= 0x20 && c < 0x7f) : is_value_char(c))) return true;
  }
  return false;
}

HeadParse refuse(HeadRefusal& refusal, int status, std::string detail) {
  refusal = {status, std::move(detail)};
  return HeadParse::kRefused;
}

bool parse_request_line(std::string_view line, RequestHead& head, HeadRefusal& refusal) {
  const std::size_t sp1 = line.find(' ');
  const std::size_t sp2 = sp1 == std::string_view::npos ? sp1 : line.find(' ', sp1 + 1);
  if (sp2 == std::string_view::npos || line.find(' ', sp2 + 1) != std::string_view::npos || sp1 == 0 ||
      sp2 == sp1 + 1) {
    refuse(refusal, 400, "the request line must be 'METHOD target HTTP/1.1'");
    return false;
  }
  head.method = std::string(line.substr(0, sp1));
  head.target = std::string(line.substr(sp1 + 1, sp2 - sp1 - 1));
  head.version = std::string(line.substr(sp2 + 1));
  const bool token =
      std::all_of(head.method.begin(), head.method.end(), [](unsigned char c) { return is_token_char(c); });
  // Raw bytes outside visible ASCII are not a request target (RFC 3986): percent-encode them.
  const bool target = std::all_of(head.target.begin(), head.target.end(),
                                  [](unsigned char c) { return c > 0x20 && c < 0x7f; });
  if (!token || !target) {
    refuse(refusal, 400,
           "the request line holds a byte that is not allowed there; percent-encode the target");
    return false;
  }
  if (head.version != "HTTP/1.1" && head.version != "HTTP/1.0") {
    const bool http = head.version.rfind("HTTP/", 0) == 0;
    refuse(refusal, http ? 505 : 400,
           http ? "only HTTP/1.1 and HTTP/1.0 are served" : "the request line must end in HTTP/1.1");
    return false;
  }
  static const char* kMethods[] = {"GET", "HEAD", "POST", "PUT", "DELETE", "OPTIONS", "PATCH"};
  if (std::none_of(std::begin(kMethods), std::end(kMethods),
                   [&](const char* m) { return head.method == m; })) {
    refuse(refusal, 501, "method " + head.method.substr(0, 32) + " is not implemented");
    return false;
  }
  return true;
}

// Content-Length: digits only (no sign, no list), without overflow.
bool parse_length(std::string_view value, uint64_t& out) {
  if (value.empty() || value.size() > 19) return false;
  out = 0;
  for (char c : value) {
    if (c < '0' || c > '9') return false;
    out = out * 10 + static_cast<uint64_t>(c - '0');
  }
  return true;
}

struct Field {
  std::string name;  // lower case
  std::string_view value;
};

// Decides the body's framing from the fields (RFC 9112 sections 6.1-6.3), and the rules on Host.
HeadParse check_fields(const std::vector<Field>& fields, RequestHead& head, HeadRefusal& refusal) {
  int hosts = 0, encodings = 0, transfer_codings = 0, lengths = 0;
  std::string_view coding, transfer;
  for (const Field& f : fields) {
    if (f.name == "host") ++hosts;
    if (f.name == "content-encoding") ++encodings, coding = f.value;
    if (f.name == "transfer-encoding") ++transfer_codings, transfer = f.value;
    if (f.name != "content-length") continue;
    uint64_t length = 0;
    if (!parse_length(f.value, length))
      return refuse(refusal, 400,
                    "Content-Length must be a decimal number of bytes, got '" +
                        std::string(f.value.substr(0, 40)) + "'");
    if (lengths++ > 0 && length != head.content_length)
      return refuse(refusal, 400, "the request has several different Content-Length headers");
    head.content_length = length;
  }
  if (head.version == "HTTP/1.1" && hosts != 1)
    return refuse(
        refusal, 400,
        hosts == 0 ? "an HTTP/1.1 request must carry a Host header" : "the request has several Host headers");
  if (transfer_codings > 0) {
    if (lengths > 0)
      return refuse(refusal, 400, "a request must not carry both Content-Length and Transfer-Encoding");
    if (transfer_codings > 1 || lower(transfer) != "chunked" || head.version != "HTTP/1.1")
      return refuse(refusal, 400,
                    "Transfer-Encoding '" + std::string(transfer.substr(0, 40)) +
                        "' is not supported; send Transfer-Encoding: chunked (HTTP/1.1) or a Content-Length");
    head.framing = BodyFraming::kChunked;
  } else if (lengths > 0) {
    head.framing = head.content_length > 0 ? BodyFraming::kLength : BodyFraming::kNone;
  }
  if (encodings > 0) {
    const std::string c = lower(coding);
    if (encodings > 1 || (c != "identity" && c != "gzip" && c != "deflate"))
      return refuse(refusal, 415,
                    "Content-Encoding '" + std::string(coding.substr(0, 40)) +
                        "' is not supported; send the body as it is, or with gzip or deflate");
  }
  return HeadParse::kComplete;
}

}  // namespace

HeadParse parse_request_head(std::string_view bytes, const HeadLimits& limits, RequestHead& head,
                             HeadRefusal& refusal) {
  head = RequestHead{};
  std::size_t pos = 0;
  while (bytes.substr(pos, 2) == "\r\n") pos += 2;  // a client may send a blank line before a request
  if (pos > limits.max_request_line) return refuse(refusal, 400, "too many empty lines before the request");
  head.skipped = pos;
  std::vector<Field> fields;
  bool request_line = true;
  for (std::size_t at = pos;;) {
    const std::size_t limit = request_line ? limits.max_request_line : limits.max_header_line;
    const std::size_t end = bytes.find("\r\n", at);
    const std::size_t length = (end == std::string_view::npos ? bytes.size() : end) - at;
    // An unfinished line may hold one byte more than the limit: the CR of its CRLF.
    const bool too_long = end != std::string_view::npos
                              ? length > limit
                              : length > limit + 1 || (length == limit + 1 && bytes.back() != '\r');
    if (too_long)
      return request_line
                 ? refuse(refusal, 414, "the request line is longer than " + std::to_string(limit) + " bytes")
                 : refuse(refusal, 431, "a header line is longer than " + std::to_string(limit) + " bytes");
    if ((end == std::string_view::npos ? bytes.size() : end + 2) - pos > limits.max_head_bytes)
      return refuse(
          refusal, 431,
          "the request headers are larger than " + std::to_string(limits.max_head_bytes) + " bytes");
    if (end == std::string_view::npos) {
      if (bad_partial_line(bytes.substr(at), request_line))
        return refuse(refusal, 400,
                      "the request head holds a byte that is not allowed there (lines end in CRLF)");
      return HeadParse::kIncomplete;
    }
    const std::string_view line = bytes.substr(at, length);
    at = end + 2;
    if (request_line) {
      if (!parse_request_line(line, head, refusal)) return HeadParse::kRefused;
      request_line = false;
      continue;
    }
    if (line.empty()) {
      head.head_bytes = at - pos;
      return check_fields(fields, head, refusal);
    }
    if (fields.size() == limits.max_headers)
      return refuse(refusal, 431,
                    "the request has more than " + std::to_string(limits.max_headers) + " headers");
    const std::size_t colon = line.find(':');
    const std::string_view name = line.substr(0, colon);
    if (colon == std::string_view::npos || name.empty() ||
        !std::all_of(name.begin(), name.end(), [](unsigned char c) { return is_token_char(c); }))
      return refuse(refusal, 400,
                    "a header line must be 'Name: value' (no space before the colon, no folded lines)");
    const std::string_view value = trim(line.substr(colon + 1));
    if (!std::all_of(value.begin(), value.end(), [](unsigned char c) { return is_value_char(c); }))
      return refuse(refusal, 400,
                    "the value of header " + std::string(name.substr(0, 40)) + " holds a control byte");
    fields.push_back({lower(name), value});
  }
}

void ChunkedBodyChecker::fail(std::string why) {
  state_ = State::kFailed;
  error_ = std::move(why);
}

// A whole size line is in line_ (with its CRLF): "HEX[;extension]".
bool ChunkedBodyChecker::end_size_line() {
  const std::string_view line(line_.data(), line_.size() - 2);
  std::size_t digits = 0;
  uint64_t size = 0;
  while (digits < line.size() && std::isxdigit(static_cast<unsigned char>(line[digits]))) {
    const char c = static_cast<char>(std::tolower(static_cast<unsigned char>(line[digits])));
    size = size * 16 + static_cast<uint64_t>(c <= '9' ? c - '0' : c - 'a' + 10);
    if (++digits > 15) break;
  }
  std::string_view rest = trim(line.substr(std::min(digits, line.size())));
  const bool extension_ok =
      rest.empty() || (rest.front() == ';' && std::all_of(rest.begin(), rest.end(),
                                                          [](unsigned char c) { return is_value_char(c); }));
  if (digits == 0 || digits > 15 || !extension_ok) {
    fail("a chunk size must be 1 to 15 hexadecimal digits, got '" + std::string(line.substr(0, 40)) + "'");
    return false;
  }
  line_.clear();
  data_left_ = size;
  state_ = size == 0 ? State::kLastLine : State::kData;
  return true;
}

std::size_t ChunkedBodyChecker::feed(const char* data, std::size_t n) {
  std::size_t i = 0;
  while (i < n && state_ != State::kDone && state_ != State::kFailed) {
    if (state_ == State::kData) {
      const std::size_t take = static_cast<std::size_t>(std::min<uint64_t>(n - i, data_left_));
      i += take;
      data_left_ -= take;
      if (data_left_ == 0) state_ = State::kDataEnd, crlf_seen_ = 0;
      continue;
    }
    const char c = data[i++];
    if (state_ == State::kDataEnd) {
      if (c != (crlf_seen_ == 0 ? '\r' : '\n'))
        fail("chunk data must be followed by CRLF");
      else if (++crlf_seen_ == 2)
        state_ = State::kSizeLine;
      continue;
    }
    line_ += c;
    if (line_.size() > 1024) {
      fail("a chunk size line is longer than 1024 bytes");
    } else if (c == '\n') {
      if (line_.size() < 2 || line_[line_.size() - 2] != '\r')
        fail("chunked body lines end in CRLF");
      else if (state_ == State::kSizeLine)
        end_size_line();
      else if (line_ == "\r\n")
        state_ = State::kDone;
      else
        fail("trailer fields after a chunked body are not supported");
    }
  }
  return i;
}

}  // namespace mds
