// GET /v1/jobs/{id}/result: The denoised mesh of a job that succeeded, streamed from the store.
#include "api.h"
#include "route.h"

namespace mds {

namespace {

ApiResponse job_result(Api& api, const ApiRequest& r) {
  auto job = api.find_job(r);
  if (!job.ok()) return status_response(job.status(), r.path);
  return api.result_response(job.value(), r);
}

}  // namespace

extern const RouteSpec k_job_result_route;
const RouteSpec k_job_result_route = {
    "GET", "/v1/jobs/{id}/result", R"(/v1/jobs/([^/]+)/result)", job_result, false, true, false};

}  // namespace mds
