// libFuzzer target: the request parsing the service owns. The input is split at the first two
// newlines into a query string, a Content-Type and a file name; the rest is the body. It runs
// what POST /v1/jobs runs before storing anything: the upload's format, the parameters (query
// and form fields), the stored-record round trip of the parameters, and the mesh reader.
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "api.h"
#include "fuzz_mesh.h"
#include "job_params.h"

namespace {

// key=value pairs separated by '&', as the HTTP layer hands them over (no percent-decoding:
// that is httplib's).
void add_fields(std::string_view query, std::multimap<std::string, std::string>& fields) {
  while (!query.empty()) {
    const std::size_t amp = query.find('&');
    const std::string_view pair = query.substr(0, amp);
    const std::size_t eq = pair.find('=');
    fields.emplace(std::string(pair.substr(0, eq)),
                   eq == std::string_view::npos ? "" : std::string(pair.substr(eq + 1)));
    if (amp == std::string_view::npos) break;
    query.remove_prefix(amp + 1);
  }
}

std::string_view next_line(std::string_view& rest) {
  const std::size_t nl = rest.find('\n');
  const std::string_view line = rest.substr(0, nl);
  rest.remove_prefix(nl == std::string_view::npos ? rest.size() : nl + 1);
  return line;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string_view rest(reinterpret_cast<const char*>(data), size);
  mds::ApiRequest request;
  add_fields(next_line(rest), request.fields);
  request.body_type = std::string(next_line(rest));
  request.filename = std::string(next_line(rest));
  request.body = std::string(rest);
  const auto format = mds::upload_format(request);
  if (!format) return 0;
  auto parsed = mds::parse_params(request.fields, *format);
  if (!parsed.ok()) {
    const mds::Problem problem = mds::problem_from_status(parsed.status());
    if (problem.status < 400 || problem.status > 499 || problem.detail.empty()) std::abort();
    return 0;
  }
  const mds::JobParams& params = parsed.value();
  // What a restart reads back must be what was stored.
  const auto again = mds::JobParams::from_json(params.to_json());
  if (!again || again->to_json() != params.to_json()) std::abort();
  md::fuzz::exercise(reinterpret_cast<const uint8_t*>(request.body.data()), request.body.size(), *format);
  return 0;
}
