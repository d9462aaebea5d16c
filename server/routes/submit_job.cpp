// POST /v1/jobs: Upload a mesh and queue a job: 202 with the job and its Location.
#include "api.h"
#include "route.h"

namespace mds {

namespace {

ApiResponse submit_job(Api& api, const ApiRequest& r) {
  auto accepted = api.accept_upload(r, api.config.max_vertices);
  if (!accepted.ok()) return status_response(accepted.status());
  const Job& job = *accepted.value();
  ApiResponse res = api.job_response(job, 202);
  res.headers.emplace_back("Location", "/v1/jobs/" + job.id);
  return res;
}

}  // namespace

extern const RouteSpec k_submit_job_route;
const RouteSpec k_submit_job_route = {"POST", "/v1/jobs", "/v1/jobs", submit_job, true, true, false};

}  // namespace mds
