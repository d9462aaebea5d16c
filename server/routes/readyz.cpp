// GET /readyz: Readiness: 503 while draining, with a full queue, or with a store that cannot be written or
// reached.
#include "api.h"
#include "route.h"

namespace mds {

namespace {

ApiResponse readyz(Api& api, const ApiRequest&) {
  if (api.runner.draining()) return json_response(503, {{"status", "draining"}});
  if (md::Status ready = api.store.ready(); !ready.ok())
    return json_response(503, {{"status", "store unavailable"}, {"detail", ready.message()}});
  auto counts = api.store.count_by_state();
  if (!counts.ok())
    return json_response(503, {{"status", "store unavailable"}, {"detail", counts.status().message()}});
  if (counts.value()[JobState::kQueued] >= api.config.queue_size)
    return json_response(503, {{"status", "queue full"}});
  return json_response(200, {{"status", "ready"}});
}

}  // namespace

extern const RouteSpec k_readyz_route;
const RouteSpec k_readyz_route = {"GET", "/readyz", "/readyz", readyz, false, false, true};

}  // namespace mds
