// DELETE /v1/jobs/{id}: Cancels a queued or running job (202), deletes a finished one (204).
#include "api.h"
#include "route.h"

namespace mds {

namespace {

ApiResponse delete_job(Api& api, const ApiRequest& r) {
  auto job = api.find_job(r);
  if (!job.ok()) return status_response(job.status(), r.path);
  if (!is_terminal(job.value().state)) {
    // A running job stops within a quarter second and the iteration under way, on whichever
    // replica runs it (its worker's next progress write or heartbeat); the resource
    // stays readable.
    auto cancelled = api.store.cancel(job.value().id);
    if (!cancelled.ok()) return status_response(cancelled.status(), r.path);
    return job_response(cancelled.value(), 202);
  }
  if (md::Status removed = api.store.remove(job.value().id); !removed.ok())
    return status_response(removed, r.path);
  api.previews.forget(job.value().id);
  ApiResponse res;
  res.status = 204;
  res.content_type.clear();
  return res;
}

}  // namespace

extern const RouteSpec k_delete_job_route;
const RouteSpec k_delete_job_route = {
    "DELETE", "/v1/jobs/{id}", R"(/v1/jobs/([^/]+))", delete_job, false, false, false};

}  // namespace mds
