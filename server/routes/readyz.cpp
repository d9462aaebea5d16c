// GET /readyz: Readiness: 503 while draining, with a full queue, or with a store that cannot be written.
#include "api.h"
#include "route.h"

namespace mds {

namespace {

ApiResponse readyz(Api& api, const ApiRequest&) {
  if (api.queue.draining()) return json_response(503, {{"status", "draining"}});
  if (api.queue.full()) return json_response(503, {{"status", "queue full"}});
  if (!api.store.writable()) return json_response(503, {{"status", "store not writable"}});
  return json_response(200, {{"status", "ready"}});
}

}  // namespace

extern const RouteSpec k_readyz_route;
const RouteSpec k_readyz_route = {"GET", "/readyz", "/readyz", readyz, false, false, true};

}  // namespace mds
