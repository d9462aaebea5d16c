// POST /v1/denoise: The synchronous form for small meshes: answers the denoised mesh.
#include "api.h"
#include "route.h"

namespace mds {

namespace {

// Waits for a POST /v1/denoise job to end, and returns it then. Cancels it, with the answer
// to give, when its client has gone (nobody would read the result) or when the server shuts
// down before it started.
md::StatusOr<JobRecord> wait_for_sync_job(Api& api, const ApiRequest& r, const std::string& id,
                                          std::optional<ApiResponse>& abandoned) {
  const std::unique_ptr<JobSubscription> changes = api.events.subscribe(id);
  for (;;) {
    MD_ASSIGN_OR_RETURN(JobRecord job, api.store.get(id));
    if (is_terminal(job.state)) return job;
    if (r.client_gone && r.client_gone()) {
      abandoned = problem_response(make_problem(499, "the client closed the connection"));
    } else if (api.runner.draining() && job.state == JobState::kQueued) {
      abandoned = status_response(md::Unavailable("the server is shutting down; retry on another instance"));
    }
    if (abandoned) {
      api.store.cancel(id);
      return job;
    }
    changes->wait(std::chrono::milliseconds(250));
  }
}

ApiResponse denoise_sync(Api& api, const ApiRequest& r) {
  const std::size_t limit = std::min(api.config.max_vertices, api.config.sync_max_vertices);
  auto accepted = api.accept_upload(r, limit);
  if (!accepted.ok()) return status_response(accepted.status());
  const std::string id = accepted.value().job.id;
  std::optional<ApiResponse> abandoned;
  auto finished = wait_for_sync_job(api, r, id, abandoned);
  ApiResponse res;
  if (abandoned) {
    res = *abandoned;
  } else if (!finished.ok()) {
    res = status_response(finished.status());
  } else if (const JobRecord& job = finished.value(); job.state == JobState::kCancelled) {
    res = problem_response(make_problem(503, "the job was cancelled"));
  } else if (job.state == JobState::kFailed && job.error) {
    res = problem_response(*job.error);
    if (job.error->status == 413)
      res.body = to_wire(
          make_problem(413, job.error->detail + "; POST /v1/denoise takes meshes up to " +
                                std::to_string(limit) + " vertices" +
                                (limit < api.config.max_vertices ? ", POST /v1/jobs larger ones" : ""))
              .to_json());
  } else {
    ApiRequest result_request = r;
    result_request.id = id;
    res = api.result_response(job, result_request);  // the open result outlives the removal below
  }
  api.store.remove(id);
  return res;
}

}  // namespace

extern const RouteSpec k_denoise_sync_route;
const RouteSpec k_denoise_sync_route = {"POST", "/v1/denoise", "/v1/denoise", denoise_sync,
                                        true,   true,          false};

}  // namespace mds
