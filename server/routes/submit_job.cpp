// POST /v1/jobs: Upload a mesh and queue a job: 202 with the job and its Location.
#include "api.h"
#include "route.h"

namespace mds {

namespace {

// With an Idempotency-Key, a retry of the same request answers 200 with the job it made.
ApiResponse submit_job(Api& api, const ApiRequest& r) {
  std::optional<std::string> key;
  if (auto it = r.headers.find("idempotency-key"); it != r.headers.end()) key = it->second;
  auto accepted = api.accept_upload(r, api.config.max_vertices, key);
  if (!accepted.ok()) return status_response(accepted.status());
  const JobRecord& job = accepted.value().job;
  ApiResponse res = job_response(job, accepted.value().existed ? 200 : 202);
  res.headers.emplace_back("Location", "/v1/jobs/" + job.id);
  return res;
}

}  // namespace

extern const RouteSpec k_submit_job_route;
const RouteSpec k_submit_job_route = {"POST", "/v1/jobs", "/v1/jobs", submit_job, true, true, false};

}  // namespace mds
