// The route table: one row per endpoint, each defined in its own file server/routes/NAME.cpp as
// k_NAME_route (the build lists them, as it does the methods), so adding an endpoint touches its
// file, its test and its path in proto/openapi.yaml (a test fails while it is missing).
#pragma once

#include <vector>

#include "api.h"

namespace mds {

// The OpenAPI path (also the metrics label), the pattern httplib matches, the handler, and how
// the request is treated: `upload` routes read a body (and check the key after reading it, so
// the connection stays in step), `long_held` ones may hold a thread for long (they share the
// threads that are not reserved for short requests), `public_route` ones need no key (probes).
struct RouteSpec {
  const char* method;
  const char* openapi_path;
  const char* regex;
  ApiResponse (*handler)(Api& api, const ApiRequest& r);
  bool upload, long_held, public_route;
};

const std::vector<const RouteSpec*>& all_routes();

}  // namespace mds
