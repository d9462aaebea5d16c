// GET /healthz: Liveness: the process answers.
#include "api.h"
#include "route.h"

namespace mds {

namespace {

ApiResponse healthz(Api&, const ApiRequest&) { return json_response(200, {{"status", "ok"}}); }

}  // namespace

extern const RouteSpec k_healthz_route;
const RouteSpec k_healthz_route = {"GET", "/healthz", "/healthz", healthz, false, false, true};

}  // namespace mds
