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
  // Subscribed before the first read, so that no change between the read and the wait is missed.
  std::shared_ptr<JobSubscription> changes = api.events.subscribe(r.id);
  auto first = api.find_job(r);
  if (!first.ok()) return status_response(first.status(), r.path);
  if (api.sse_clients.fetch_add(1) >= api.config.max_sse_clients) {
    --api.sse_clients;
    return status_response(md::Unavailable("too many event streams; poll GET /v1/jobs/{id} instead"));
  }
  ApiResponse res;
  res.content_type = "text/event-stream";
  res.headers.emplace_back("Cache-Control", "no-store");
  // Counted from the check above until the stream's last copy is gone.
  res.stream = [&api, changes, job = std::move(first).value(),
                counted = std::shared_ptr<void>(nullptr, [&api](void*) { --api.sse_clients; })](
                   const StreamWriter& write) mutable {
    bool changed = true;  // the first event is the job as it is now
    bool sent = false;
    auto last_write = std::chrono::steady_clock::now() - std::chrono::seconds(1);
    for (;;) {
      if (api.closing) {
        write(sse_event("shutdown", job.version, job_to_json(job)));
        break;
      }
      if (!changed) {  // nothing new: every 15 s a comment keeps proxies from closing the stream
        if (std::chrono::steady_clock::now() - last_write >= std::chrono::seconds(15)) {
          if (!write(": keep-alive\n\n")) break;
          last_write = std::chrono::steady_clock::now();
        }
        // Short waits, so that a shutdown is seen within a quarter second.
        changed = changes->wait(std::chrono::milliseconds(250));
        continue;
      }
      // At most ten events a second: a client far away (or slow to read) is not sent one per
      // iteration; each event carries the job as it is when sent.
      const auto since = std::chrono::steady_clock::now() - last_write;
      if (since < std::chrono::milliseconds(100))
        std::this_thread::sleep_for(std::chrono::milliseconds(100) - since);
      changed = false;
      auto now = api.store.get(job.id);
      if (!now.ok() && now.status().code() == md::StatusCode::kNotFound) {
        write(sse_event("deleted", job.version, job_to_json(job)));
        break;
      }
      if (!now.ok()) continue;  // the store is unreachable for now: keep the stream, try at the next change
      if (sent && now.value().version == job.version) continue;  // woken, but nothing changed
      sent = true;
      job = std::move(now).value();
      last_write = std::chrono::steady_clock::now();
      if (!write(sse_event(is_terminal(job.state) ? state_name(job.state) : "progress", job.version,
                           job_to_json(job))) ||
          is_terminal(job.state))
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
