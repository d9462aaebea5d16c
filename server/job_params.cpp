#include "job_params.h"

namespace mds {

JobParams::JobParams() : method{&md::default_method(), md::default_params(md::default_method())} {}

md::StatusOr<JobParams> parse_params(const std::multimap<std::string, std::string>& fields,
                                     md::MeshFormat input_format) {
  JobParams out;
  // The input's own format when it can carry the saliency, else glb.
  out.output = md::format_spec(input_format).keeps_saliency ? input_format : md::MeshFormat::kGlb;
  std::map<std::string, std::string, std::less<>> method_fields;
  const md::MethodSpec* method = &md::default_method();
  for (const auto& [key, value] : fields) {
    if (fields.count(key) > 1)  // which one was meant? Refused rather than guessed
      return md::InvalidInput("parameter " + key.substr(0, 40) + " is given more than once");
    if (key == "format" || key == "file") continue;  // the upload's own format; the multipart part
    if (key == "output") {
      const auto f = md::format_from_name(value);
      if (!f || !md::format_spec(*f).keeps_saliency)
        return md::Unprocessable("parameter output must be one of " + md::format_names(true) + ", got '" +
                                 value.substr(0, 40) + "'");
      out.output = *f;
    } else if (key == "draco") {
      if (value != "true" && value != "false" && value != "1" && value != "0")
        return md::Unprocessable("parameter draco must be true or false, got '" + value.substr(0, 40) + "'");
      out.draco = value == "true" || value == "1";
    } else if (key == "method") {
      method = md::find_method(value);
      if (!method)
        return md::Unprocessable("parameter method must be one of: " + md::method_names() + "; got '" +
                                 value.substr(0, 40) + "'");
    } else {
      method_fields[key] = value;  // checked against the method's own parameters below
    }
  }
  auto values = md::resolve_params(*method, method_fields);
  if (!values.ok())
    return md::Unprocessable(values.status().message() +
                             " (every method also takes output, draco and format)");
  out.method = {method, std::move(values).value()};
  if (out.draco && out.output == md::MeshFormat::kDrc)
    return md::Unprocessable("draco=true applies to glTF output; output=drc is always Draco");
  return out;
}

nlohmann::json JobParams::to_json() const {
  nlohmann::json j = {{"method", method.method->name}, {"output", md::format_name(output)}, {"draco", draco}};
  for (const md::ParamSpec& p : method.method->params) {
    const double v = method.values.at(p.name);
    if (p.type == md::ParamType::kInteger)
      j[p.name] = static_cast<int64_t>(v);
    else
      j[p.name] = v;
  }
  return j;
}

nlohmann::json JobParams::to_stored_json() const {
  nlohmann::json j = to_json();
  j["max_vertices"] = max_vertices;
  return j;
}

// Read back from a job record (or an older record: its parameters are re-checked, and those
// its method does not have are dropped).
std::optional<JobParams> JobParams::from_json(const nlohmann::json& j) {
  if (!j.is_object()) return std::nullopt;
  JobParams p;
  const md::MethodSpec* method = md::find_method(j.value("method", md::default_method().name));
  if (!method) return std::nullopt;
  md::ParamValues given;
  for (const md::ParamSpec& spec : method->params)
    if (auto it = j.find(spec.name); it != j.end() && it->is_number()) given[spec.name] = it->get<double>();
  auto values = md::resolve_params(*method, given);
  if (!values.ok()) return std::nullopt;
  p.method = {method, std::move(values).value()};
  const auto f = md::format_from_name(j.value("output", std::string("glb")));
  if (!f) return std::nullopt;
  p.output = *f;
  p.draco = j.value("draco", false);
  p.max_vertices = j.value("max_vertices", std::size_t{0});
  return p;
}

}  // namespace mds
