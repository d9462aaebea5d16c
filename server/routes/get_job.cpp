// GET /v1/jobs/{id}: A job: state, progress, parameters, statistics, error.
#include "api.h"
#include "route.h"

namespace mds {

namespace {

ApiResponse get_job(Api& api, const ApiRequest& r) {
  auto job = api.store.find(r.id);
  if (!job) return no_such_job(r);
  return api.job_response(*job, 200);
}

}  // namespace

extern const RouteSpec k_get_job_route;
const RouteSpec k_get_job_route = {"GET", "/v1/jobs/{id}", R"(/v1/jobs/([^/]+))", get_job, false, false,
                                   false};

}  // namespace mds
