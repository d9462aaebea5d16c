// GET /metrics: Prometheus text format.
#include "api.h"
#include "route.h"

namespace mds {

namespace {

ApiResponse metrics(Api& api, const ApiRequest&) {
  std::map<std::string, double> gauges;
  const auto counts = api.store.count_by_state();
  for (JobState s : {JobState::kQueued, JobState::kRunning, JobState::kSucceeded, JobState::kFailed,
                     JobState::kCancelled}) {
    auto it = counts.find(s);
    gauges[std::string("meshdenoise_jobs{state=\"") + state_name(s) + "\"}"] =
        it == counts.end() ? 0.0 : double(it->second);
  }
  gauges["meshdenoise_queue_depth"] = static_cast<double>(api.queue.depth());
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
