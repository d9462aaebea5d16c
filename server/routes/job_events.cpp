// GET /v1/jobs/{id}/events: A job's progress as Server-Sent Events until it ends.
#include "api.h"
#include "route.h"

#include <thread>

namespace mds {

namespace {

std::string sse_event(const char* event, uint64_t id, const nlohmann::json& data) {
  return std::string("event: ") + event + "\nid: " + std::to_string(id) + "\ndata: " + to_wire(data) + "\n\n";
}

ApiResponse job_events(Api& api, const ApiRequest& r) {
  auto job = api.store.find(r.id);
  if (!job) return no_such_job(r);
  if (api.sse_clients.fetch_add(1) >= api.config.max_sse_clients) {
    --api.sse_clients;
    return status_response(md::Unavailable("too many event streams; poll GET /v1/jobs/{id} instead"));
  }
  ApiResponse res;
  res.content_type = "text/event-stream";
  res.headers.emplace_back("Cache-Control", "no-store");
  // Counted from the check above until the stream's last copy is gone.
  res.stream = [&api, job, counted = std::shared_ptr<void>(nullptr, [&api](void*) { --api.sse_clients; })](
                   const StreamWriter& write) {
    uint64_t seen = ~uint64_t{0};
    auto last_write = std::chrono::steady_clock::now() - std::chrono::seconds(1);
    for (;;) {
      if (api.closing) {
        write(sse_event("shutdown", seen == ~uint64_t{0} ? 0 : seen,
                        job_to_json(*job, api.queue.position(*job))));
        break;
      }
      // Short waits, so that a shutdown is seen within a quarter second.
      const uint64_t version = api.events.wait(*job, seen, std::chrono::milliseconds(250));
      if (version == seen) {  // nothing new: every 15 s a comment keeps proxies from closing the stream
        if (std::chrono::steady_clock::now() - last_write < std::chrono::seconds(15)) continue;
        if (!write(": keep-alive\n\n")) break;
        last_write = std::chrono::steady_clock::now();
        continue;
      }
      // At most ten events a second: a client far away (or slow to read) is not sent one per
      // iteration; each event carries the job as it is when sent.
      const auto since = std::chrono::steady_clock::now() - last_write;
      if (since < std::chrono::milliseconds(100))
        std::this_thread::sleep_for(std::chrono::milliseconds(100) - since);
      seen = version_of(*job);
      last_write = std::chrono::steady_clock::now();
      const nlohmann::json body = job_to_json(*job, api.queue.position(*job));
      const JobState state = state_of(*job);
      if (!write(sse_event(is_terminal(state) ? state_name(state) : "progress", seen, body)) ||
          is_terminal(state))
        break;
    }
  };
  return res;
}

}  // namespace

extern const RouteSpec k_job_events_route;
const RouteSpec k_job_events_route = {
    "GET", "/v1/jobs/{id}/events", R"(/v1/jobs/([^/]+)/events)", job_events, false, true, false};

}  // namespace mds
