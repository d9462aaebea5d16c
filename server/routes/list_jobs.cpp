// GET /v1/jobs: The most recent jobs, newest first, a page at a time (page_size, page_token).
#include "api.h"
#include "route.h"

namespace mds {

namespace {

constexpr std::size_t kDefaultPageSize = 20, kMaxPageSize = 100;

// page_size and page_token, each at most once; nothing else (a typo is not silently ignored).
md::Status parse_list_query(const ApiRequest& r, std::size_t& page_size, std::optional<JobCursor>& after) {
  for (const auto& [key, value] : r.fields) {
    if (r.fields.count(key) > 1)
      return md::InvalidInput("parameter " + key.substr(0, 40) + " is given more than once");
    if (key == "page_size") {
      const bool digits =
          !value.empty() && value.size() <= 3 && value.find_first_not_of("0123456789") == std::string::npos;
      const std::size_t n = digits ? std::stoul(value) : 0;
      if (n < 1 || n > kMaxPageSize)
        return md::InvalidInput("parameter page_size must be an integer from 1 to " +
                                std::to_string(kMaxPageSize) + ", got '" + value.substr(0, 40) + "'");
      page_size = n;
    } else if (key == "page_token") {
      after = cursor_from_token(value);
      if (!after)
        return md::InvalidInput("parameter page_token is not one this service gave (next_page_token)");
    } else {
      return md::InvalidInput("GET /v1/jobs takes page_size and page_token, not " + key.substr(0, 40));
    }
  }
  return md::Status::Ok();
}

ApiResponse list_jobs(Api& api, const ApiRequest& r) {
  std::size_t page_size = kDefaultPageSize;
  std::optional<JobCursor> after;
  if (md::Status bad = parse_list_query(r, page_size, after); !bad.ok()) return status_response(bad, r.path);
  auto page = api.store.list(page_size, after);
  if (!page.ok()) return status_response(page.status(), r.path);
  nlohmann::json jobs = nlohmann::json::array();
  for (const JobRecord& job : page.value().jobs) jobs.push_back(job_to_json(job));
  nlohmann::json body = {{"jobs", std::move(jobs)}};
  if (page.value().next) {
    const std::string token = cursor_token(*page.value().next);
    body["next_page_token"] = token;
    body["links"] = {{"next", "/v1/jobs?page_size=" + std::to_string(page_size) + "&page_token=" + token}};
  }
  return json_response(200, body);
}

}  // namespace

extern const RouteSpec k_list_jobs_route;
const RouteSpec k_list_jobs_route = {"GET", "/v1/jobs", R"(/v1/jobs)", list_jobs, false, false, false};

}  // namespace mds
