// GET /: The browser page: upload a mesh, follow its job, see input and result in 3D, list jobs.
// Its files need no key (they hold no data); the page sends the key the user types with every
// API request it makes.
#include "api.h"
#include "route.h"

namespace mds {

namespace {

ApiResponse page(Api&, const ApiRequest& r) { return ui_asset_response("index.html", r); }

}  // namespace

extern const RouteSpec k_page_route;
const RouteSpec k_page_route = {"GET", "/", R"(/)", page, false, false, true};

}  // namespace mds
