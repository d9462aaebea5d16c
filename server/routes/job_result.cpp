// GET /v1/jobs/{id}/result: The denoised mesh of a job that succeeded, streamed from the store.
#include "api.h"
#include "route.h"

namespace mds {

namespace {

ApiResponse job_result(Api& api, const ApiRequest& r) {
  auto job = api.store.find(r.id);
  if (!job) return no_such_job(r);
  return api.result_response(*job, r);
}

}  // namespace

extern const RouteSpec k_job_result_route;
const RouteSpec k_job_result_route = {
    "GET", "/v1/jobs/{id}/result", R"(/v1/jobs/([^/]+)/result)", job_result, false, true, false};

}  // namespace mds
