// GET /v1/info: Version, limits, the method and format tables.
#include "api.h"
#include "route.h"
#include "table_json.h"

namespace mds {

namespace {

const char* kVersion = "0.1.0";

ApiResponse info(Api& api, const ApiRequest&) {
  return json_response(200, {{"name", "meshdenoise"},
                             {"version", kVersion},
                             {"methods", methods_info_json()},
                             {"input_formats", md::format_name_list(false)},
                             {"output_formats", md::format_name_list(true)},
                             {"limits",
                              {{"max_upload_bytes", api.config.max_upload_bytes},
                               {"max_vertices", api.config.max_vertices},
                               {"sync_max_vertices", api.config.sync_max_vertices},
                               {"queue_size", api.config.queue_size},
                               {"workers", api.config.workers},
                               {"retention_seconds", api.config.retention_seconds}}},
                             {"auth", api.config.api_key.empty() ? "none" : "api-key"}});
}

}  // namespace

extern const RouteSpec k_info_route;
const RouteSpec k_info_route = {"GET", "/v1/info", "/v1/info", info, false, false, false};

}  // namespace mds
