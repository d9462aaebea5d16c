// The method and format tables (core/denoise/method_registry.h, core/io/formats.h) as JSON: the
// `methods` and formats of GET /v1/info and proto/tables.schema.json, which the OpenAPI
// description refers to. Both come from here, so they agree with the tables, and with the CLI's
// --help, by construction.
#pragma once

#include <nlohmann/json.hpp>

#include "denoise/method_registry.h"
#include "io/formats.h"

namespace mds {

// One parameter as a JSON Schema (type, range, default, unit, description).
nlohmann::json param_schema(const md::ParamSpec& param);
// GET /v1/info `methods`: name, default, description, parameters, stages.
nlohmann::json methods_info_json();
// The JSON Schema document checked in as proto/tables.schema.json (meshdenoise-server
// --print-table-schema writes it; a test compares the two).
nlohmann::json table_schema_document();

}  // namespace mds
