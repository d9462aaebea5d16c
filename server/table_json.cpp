#include "table_json.h"

#include <set>

namespace mds {

namespace {

const char* type_name(md::ParamType t) { return t == md::ParamType::kInteger ? "integer" : "number"; }

nlohmann::json default_value(const md::ParamSpec& p) {
  if (p.type == md::ParamType::kInteger) return static_cast<int64_t>(p.default_value);
  return p.default_value;
}

// A parameter name as one query field of any method: its type, and what it is in each method.
nlohmann::json query_field_schema(const std::string& name) {
  std::string description;
  bool every_integer = true;
  for (const md::MethodSpec* m : md::all_methods()) {
    const md::ParamSpec* p = md::find_param(*m, name);
    if (!p) continue;
    every_integer = every_integer && p->type == md::ParamType::kInteger;
    description += (description.empty() ? "" : "; ") + m->name + ": " + p->description;
  }
  return {{"type", every_integer ? "integer" : "number"}, {"description", description}};
}

}  // namespace

nlohmann::json param_schema(const md::ParamSpec& p) {
  nlohmann::json s = {
      {"type", type_name(p.type)}, {"default", default_value(p)}, {"description", p.description}};
  s[p.min_exclusive ? "exclusiveMinimum" : "minimum"] = p.min;
  s[p.max_exclusive ? "exclusiveMaximum" : "maximum"] = p.max;
  if (!p.unit.empty()) s["unit"] = p.unit;
  return s;
}

nlohmann::json methods_info_json() {
  nlohmann::json list = nlohmann::json::array();
  for (const md::MethodSpec* m : md::all_methods()) {
    nlohmann::json params = nlohmann::json::object();
    for (const md::ParamSpec& p : m->params) params[p.name] = param_schema(p);
    list.push_back({{"name", m->name},
                    {"default", m->is_default},
                    {"description", m->summary},
                    {"parameters", params},
                    {"stages", m->stages}});
  }
  return list;
}

nlohmann::json table_schema_document() {
  std::vector<std::string> names;
  std::set<std::string> fields;
  nlohmann::json by_method = nlohmann::json::array();
  for (const md::MethodSpec* m : md::all_methods()) {
    names.push_back(m->name);
    nlohmann::json properties = {{"method", {{"const", m->name}}}};
    std::vector<std::string> required = {"method"};
    for (const md::ParamSpec& p : m->params) {
      properties[p.name] = param_schema(p);
      required.push_back(p.name);
      fields.insert(p.name);
    }
    by_method.push_back({{"type", "object"},
                         {"description", m->summary},
                         {"properties", properties},
                         {"required", required}});
  }
  nlohmann::json query = nlohmann::json::object();
  for (const std::string& name : fields) query[name] = query_field_schema(name);
  return {
      {"$schema", "https://json-schema.org/draft/2020-12/schema"},
      {"$id", "tables.schema.json"},
      {"title", "meshdenoise methods with their parameters, and formats"},
      {"description",
       "Generated from the method table (core/denoise/methods/) and the format table (core/io/formats/) by "
       "meshdenoise-server --print-table-schema; do not edit. GET /v1/info serves the same tables."},
      {"$defs",
       {{"InputFormat", {{"type", "string"}, {"enum", md::format_name_list(false)}}},
        {"OutputFormat", {{"type", "string"}, {"enum", md::format_name_list(true)}}},
        {"ContentType",
         {{"description", "The content type of each format, for uploads and results."},
          {"enum",
           [] {
             std::vector<std::string> types;
             for (md::MeshFormat f : md::all_formats()) types.emplace_back(f.spec().content_type);
             return types;
           }()}}},
        {"MethodName", {{"type", "string"}, {"enum", names}, {"default", md::default_method().name}}},
        {"QueryParameters",
         {{"type", "object"},
          {"description",
           "Every parameter of any method, as query or form fields; a job takes those of its method."},
          {"properties", query}}},
        {"MethodParameters",
         {{"description", "The method of a job with the value of each of its parameters."},
          {"oneOf", by_method}}}}}};
}

}  // namespace mds
