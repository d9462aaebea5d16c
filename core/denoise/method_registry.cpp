#include "denoise/method_registry.h"

#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "denoise/tensor_field.h"

namespace md {

// The list the build generates from core/denoise/methods/*.cpp (method_list.cpp.in).
const std::vector<const MethodSpec*>& registered_methods();

std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

std::string range_text(const ParamSpec& p) {
  return std::string(p.min_exclusive ? "(" : "[") + number_text(p.min) + ", " + number_text(p.max) +
         (p.max_exclusive ? ")" : "]");
}

namespace {

Status out_of_range(const ParamSpec& p, std::string_view got) {
  return Unprocessable("parameter " + p.name + " must be " +
                       (p.type == ParamType::kInteger ? "an integer" : "a number") + " in " + range_text(p) +
                       ", got " + std::string(got.substr(0, 40)));
}

// Which methods have a parameter called `name` ("" when none has).
std::string methods_with(std::string_view name) {
  std::string list;
  for (const MethodSpec* m : all_methods())
    if (find_param(*m, name)) list += (list.empty() ? "" : ", ") + m->name;
  return list;
}

Status not_a_param_of(const MethodSpec& method, std::string_view name) {
  std::string known;
  for (const ParamSpec& p : method.params) known += (known.empty() ? "" : ", ") + p.name;
  const std::string others = methods_with(name);
  const std::string shown(name.substr(0, 40));
  if (!others.empty())
    return Unprocessable("parameter " + shown + " is one of " + others + ", not of method " + method.name +
                         "; its parameters are " + known);
  return Unprocessable("unknown parameter '" + shown + "' for method " + method.name +
                       "; its parameters are " + known);
}

template <typename Given, typename Parse>
StatusOr<ParamValues> resolve(const MethodSpec& method, const Given& given, Parse parse) {
  ParamValues values = default_params(method);
  for (const auto& [name, value] : given) {
    const ParamSpec* p = find_param(method, name);
    if (!p) return not_a_param_of(method, name);
    MD_ASSIGN_OR_RETURN(values[p->name], parse(*p, value));
  }
  if (method.check) MD_RETURN_IF_ERROR(method.check(values));
  return values;
}

}  // namespace

const std::vector<const MethodSpec*>& all_methods() { return registered_methods(); }

const MethodSpec* find_method(std::string_view name) {
  for (const MethodSpec* m : all_methods())
    if (m->name == name) return m;
  return nullptr;
}

const MethodSpec& default_method() {
  for (const MethodSpec* m : all_methods())
    if (m->is_default) return *m;
  return *all_methods().front();  // the registry test requires exactly one default
}

std::string method_names() {
  std::string names;
  for (const MethodSpec* m : all_methods()) names += (names.empty() ? "" : ", ") + m->name;
  return names;
}

ParamSpec crease_angle_param(std::string description) {
  return {"crease_angle", ParamType::kNumber,    10.0, 0.0, 180.0, true, true,
          "degrees",      std::move(description)};
}

const ParamSpec* find_param(const MethodSpec& method, std::string_view name) {
  for (const ParamSpec& p : method.params)
    if (p.name == name) return &p;
  return nullptr;
}

ParamValues default_params(const MethodSpec& method) {
  ParamValues values;
  for (const ParamSpec& p : method.params) values[p.name] = p.default_value;
  return values;
}

Status check_param(const ParamSpec& p, double v) {
  const bool below = p.min_exclusive ? !(v > p.min) : !(v >= p.min);
  const bool above = p.max_exclusive ? !(v < p.max) : !(v <= p.max);
  if (below || above || (p.type == ParamType::kInteger && v != std::floor(v)))
    return out_of_range(p, number_text(v));
  return Status::Ok();
}

StatusOr<double> parse_param(const ParamSpec& p, std::string_view text) {
  double v = 0;
  const char* end = text.data() + text.size();
  const auto r = std::from_chars(text.data(), end, v);
  if (r.ec != std::errc() || r.ptr != end || !std::isfinite(v))
    return Unprocessable("parameter " + p.name + " must be a number, got '" +
                         std::string(text.substr(0, 40)) + "'");
  if (Status s = check_param(p, v); !s.ok()) return out_of_range(p, text);
  return v;
}

StatusOr<ParamValues> resolve_params(const MethodSpec& method,
                                     const std::map<std::string, std::string, std::less<>>& given) {
  return resolve(method, given,
                 [](const ParamSpec& p, const std::string& text) { return parse_param(p, text); });
}

StatusOr<ParamValues> resolve_params(const MethodSpec& method, const ParamValues& given) {
  return resolve(method, given, [](const ParamSpec& p, double v) -> StatusOr<double> {
    MD_RETURN_IF_ERROR(check_param(p, v));
    return v;
  });
}

StatusOr<MethodRequest> method_request(std::string_view name, const ParamValues& given) {
  const MethodSpec* method = name.empty() ? &default_method() : find_method(name);
  if (!method)
    return Unprocessable("method must be one of: " + method_names() + "; got '" +
                         std::string(name.substr(0, 40)) + "'");
  MD_ASSIGN_OR_RETURN(ParamValues values, resolve_params(*method, given));
  return MethodRequest{method, std::move(values)};
}

StatusOr<DenoiseResult> add_saliency(StatusOr<DenoiseResult> r, double crease_angle_deg,
                                     const RunControl& control) {
  if (!r.ok()) return r;
  if (control.cancelled()) return Cancelled();
  DenoiseResult& result = r.value();
  const auto t0 = std::chrono::steady_clock::now();
  result.saliency = compute_saliency(result.mesh, crease_angle_deg, control.threads);  // §5
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  add_stage_time(result.stages, "saliency", seconds);
  result.seconds += seconds;
  control.report("saliency", 1, 1);
  return r;
}

StatusOr<DenoiseResult> denoise(const TriMesh& mesh, const MethodSpec& method, const ParamValues& values,
                                const RunControl& control) {
  RunControl run = control;
  if (run.threads == 0 && mesh.face_count() < kOneThreadBelowFaces) run.threads = 1;
  StatusOr<DenoiseResult> r = method.run(mesh, values, run);
  if (!r.ok() || !r.value().saliency.classes.empty()) return r;  // ntf computes §5 with its own tensors
  return add_saliency(std::move(r), values.at("crease_angle"), run);
}

}  // namespace md
