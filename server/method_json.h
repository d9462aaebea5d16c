// The method table (core/denoise/method_registry.h) as JSON: the `methods` of GET /v1/info and
// proto/methods.schema.json, which the OpenAPI description refers to. Both come from here, so
// they agree with the table, and with the CLI's --help, by construction.
#pragma once

#include <nlohmann/json.hpp>

#include "denoise/method_registry.h"

namespace mds {

// One parameter as a JSON Schema (type, range, default, unit, description).
nlohmann::json param_schema(const md::ParamSpec& param);
// GET /v1/info `methods`: name, default, description, parameters, stages.
nlohmann::json methods_info_json();
// The JSON Schema document checked in as proto/methods.schema.json (meshdenoise-server
// --print-method-schema writes it; a test compares the two).
nlohmann::json method_schema_document();

}  // namespace mds
