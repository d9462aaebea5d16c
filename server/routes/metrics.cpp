// GET /metrics: Prometheus text format.
#include "api.h"
#include "route.h"

namespace mds {

namespace {

ApiResponse metrics(Api& api, const ApiRequest&) {
  std::map<std::string, double> gauges;
  // The store's counts: the cluster's, when the store is shared. Left out when it cannot be reached.
  if (auto counts = api.store.count_by_state(); counts.ok()) {
    for (JobState s : {JobState::kQueued, JobState::kRunning, JobState::kSucceeded, JobState::kFailed,
                       JobState::kCancelled})
      gauges[std::string("meshdenoise_jobs{state=\"") + state_name(s) + "\"}"] =
          static_cast<double>(counts.value()[s]);
    gauges["meshdenoise_queue_depth"] = static_cast<double>(counts.value()[JobState::kQueued]);
  }
  gauges["meshdenoise_replica_info{replica=\"" + api.config.replica_id + "\"}"] = 1.0;
  gauges["meshdenoise_jobs_running_here"] = static_cast<double>(api.runner.running());
  gauges["meshdenoise_queue_capacity"] = static_cast<double>(api.config.queue_size);
  gauges["meshdenoise_sse_clients"] = static_cast<double>(api.sse_clients.load());
  ApiResponse res;
  res.content_type = "text/plain; version=0.0.4";
  res.body = api.metrics.render(gauges);
  return res;
}

}  // namespace

extern const RouteSpec k_metrics_route;
const RouteSpec k_metrics_route = {"GET", "/metrics", "/metrics", metrics, false, false, true};

}  // namespace mds
