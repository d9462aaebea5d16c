// GET /v1/jobs/{id}: A job: state, progress, parameters, statistics, error.
#include "api.h"
#include "route.h"

namespace mds {

namespace {

ApiResponse get_job(Api& api, const ApiRequest& r) {
  auto job = api.find_job(r);
  if (!job.ok()) return status_response(job.status(), r.path);
  return job_response(job.value(), 200);
}

}  // namespace

extern const RouteSpec k_get_job_route;
const RouteSpec k_get_job_route = {"GET", "/v1/jobs/{id}", R"(/v1/jobs/([^/]+))", get_job, false, false,
                                   false};

}  // namespace mds
