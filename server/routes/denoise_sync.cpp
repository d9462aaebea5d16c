// POST /v1/denoise: The synchronous form for small meshes: answers the denoised mesh.
#include "api.h"
#include "route.h"

namespace mds {

namespace {

// Waits for a POST /v1/denoise job to end. Cancels it, with the answer to give, when its client
// has gone (nobody would read the result) or when the server shuts down before it started.
std::optional<ApiResponse> wait_for_sync_job(Api& api, const ApiRequest& r, const std::shared_ptr<Job>& job) {
  uint64_t seen = ~uint64_t{0};
  for (;;) {
    seen = api.events.wait(*job, seen, std::chrono::milliseconds(250));
    const JobState state = state_of(*job);
    if (is_terminal(state)) return std::nullopt;
    if (r.client_gone && r.client_gone()) {
      api.queue.cancel(job);
      return problem_response(make_problem(499, "the client closed the connection"));
    }
    if (api.queue.draining() && state == JobState::kQueued) {
      api.queue.cancel(job);
      return status_response(md::Unavailable("the server is shutting down; retry on another instance"));
    }
  }
}

ApiResponse denoise_sync(Api& api, const ApiRequest& r) {
  const std::size_t limit = std::min(api.config.max_vertices, api.config.sync_max_vertices);
  auto accepted = api.accept_upload(r, limit);
  if (!accepted.ok()) return status_response(accepted.status());
  const std::shared_ptr<Job>& job = accepted.value().job;
  if (std::optional<ApiResponse> abandoned = wait_for_sync_job(api, r, job)) {
    api.store.remove(job->id);
    return *abandoned;
  }
  ApiRequest result_request = r;
  result_request.id = job->id;
  ApiResponse res = api.result_response(*job, result_request);
  {
    std::lock_guard<std::mutex> lock(job->mutex);
    if (res.status != 200 && job->error) {
      res = problem_response(*job->error);
      if (job->error->status == 413)
        res.body = to_wire(
            make_problem(413, job->error->detail + "; POST /v1/denoise takes meshes up to " +
                                  std::to_string(limit) + " vertices" +
                                  (limit < api.config.max_vertices ? ", POST /v1/jobs larger ones" : ""))
                .to_json());
    }
    if (job->state == JobState::kCancelled)
      res = problem_response(make_problem(503, "the job was cancelled"));
  }
  api.store.remove(job->id);
  return res;
}

}  // namespace

extern const RouteSpec k_denoise_sync_route;
const RouteSpec k_denoise_sync_route = {"POST", "/v1/denoise", "/v1/denoise", denoise_sync,
                                        true,   true,          false};

}  // namespace mds
