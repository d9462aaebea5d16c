// DELETE /v1/jobs/{id}: Cancels a queued or running job (202), deletes a finished one (204).
#include "api.h"
#include "route.h"

namespace mds {

namespace {

ApiResponse delete_job(Api& api, const ApiRequest& r) {
  auto job = api.store.find(r.id);
  if (!job) return no_such_job(r);
  if (!is_terminal(state_of(*job))) {
    api.queue.cancel(job);  // a running job stops within one iteration; the resource stays readable
    return api.job_response(*job, 202);
  }
  api.store.remove(job->id);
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
