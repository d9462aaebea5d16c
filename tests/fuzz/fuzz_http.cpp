// libFuzzer target: whole raw HTTP requests through the framing the service owns
// (server/http_framing.h), as the front reads them: the head parsed from every prefix of the
// input (arriving in pieces must give the same verdict as arriving whole), then the body's
// bytes through the chunked-body checker. Invariants: a refusal has a 4xx/5xx status and a
// message; a complete head lies within the input and its limits; the checker never claims more
// bytes than it was given.
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "http_framing.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  mds::HeadLimits limits;
  limits.max_request_line = 256, limits.max_header_line = 256, limits.max_headers = 16,
  limits.max_head_bytes = 2048;
  mds::RequestHead head;
  mds::HeadRefusal refusal;
  const mds::HeadParse whole = mds::parse_request_head(bytes, limits, head, refusal);
  if (whole == mds::HeadParse::kRefused &&
      (refusal.status < 400 || refusal.status > 599 || refusal.detail.empty()))
    std::abort();
  if (whole == mds::HeadParse::kComplete) {
    if (head.skipped + head.head_bytes > size || head.head_bytes > limits.max_head_bytes) std::abort();
    // A prefix that ends before the head never completes it, and never refuses what the whole accepts.
    for (std::size_t cut = head.skipped; cut < head.skipped + head.head_bytes; cut += 7) {
      mds::RequestHead partial;
      mds::HeadRefusal why;
      if (mds::parse_request_head(bytes.substr(0, cut), limits, partial, why) != mds::HeadParse::kIncomplete)
        std::abort();
    }
    if (head.framing == mds::BodyFraming::kChunked) {
      const std::string_view body = bytes.substr(head.skipped + head.head_bytes);
      mds::ChunkedBodyChecker checker;
      std::size_t taken = 0;
      for (std::size_t at = 0; at < body.size() && !checker.done() && !checker.failed(); at += 5) {
        const std::size_t n = std::min<std::size_t>(5, body.size() - at);
        const std::size_t used = checker.feed(body.data() + at, n);
        if (used > n || (used < n && !checker.done() && !checker.failed())) std::abort();
        taken += used;
      }
      if (taken > body.size() || (checker.failed() && checker.error().empty())) std::abort();
    }
  }
  return 0;
}
