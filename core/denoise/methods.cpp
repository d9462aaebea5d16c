#include "denoise/methods.h"

#include <chrono>

#include "denoise/ntf.h"
#include "denoise/tensor_field.h"

namespace md {

namespace {
struct MethodName {
  Method method;
  const char* name;
};
constexpr MethodName kNames[] = {
    {Method::kNtf, "ntf"},           {Method::kLaplacian, "laplacian"},
    {Method::kTaubin, "taubin"},     {Method::kAmcf, "amcf"},
    {Method::kFnf, "fnf"},           {Method::kBilateralNormal, "bilateral-normal"},
    {Method::kGuidedNormal, "guided-normal"}, {Method::kAdaptive, "adaptive"},
};
}  // namespace

std::optional<Method> method_from_name(std::string_view name) {
  for (const MethodName& m : kNames)
    if (name == m.name) return m.method;
  return std::nullopt;
}

const char* method_name(Method method) {
  for (const MethodName& m : kNames)
    if (m.method == method) return m.name;
  return "?";
}

const std::vector<Method>& all_methods() {
  static const std::vector<Method> methods = [] {
    std::vector<Method> v;
    for (const MethodName& m : kNames) v.push_back(m.method);
    return v;
  }();
  return methods;
}

void set_main_iterations(MethodOptions& o, int iterations) {
  switch (o.method) {
    case Method::kNtf: o.ntf.iterations = iterations; break;
    case Method::kLaplacian: o.laplacian.iterations = iterations; break;
    case Method::kTaubin: o.taubin.iterations = iterations; break;
    case Method::kAmcf: o.amcf.iterations = iterations; break;
    case Method::kFnf: o.fnf.iterations = iterations; break;
    case Method::kBilateralNormal: o.bilateral.normal_iterations = iterations; break;
    case Method::kGuidedNormal: o.guided.normal_iterations = iterations; break;
    case Method::kAdaptive: o.adaptive.max_outer_iterations = iterations; break;
  }
}

int main_iterations(const MethodOptions& o) {
  switch (o.method) {
    case Method::kNtf: return o.ntf.iterations;
    case Method::kLaplacian: return o.laplacian.iterations;
    case Method::kTaubin: return o.taubin.iterations;
    case Method::kAmcf: return o.amcf.iterations;
    case Method::kFnf: return o.fnf.iterations;
    case Method::kBilateralNormal: return o.bilateral.normal_iterations;
    case Method::kGuidedNormal: return o.guided.normal_iterations;
    case Method::kAdaptive: return o.adaptive.max_outer_iterations;
  }
  return 0;
}

void set_crease_angle(MethodOptions& o, double degrees) {
  o.ntf.crease_angle_deg = degrees;
  o.amcf.crease_angle_deg = degrees;
  o.saliency_crease_angle_deg = degrees;
}

StatusOr<DenoiseResult> denoise(const TriMesh& mesh, const MethodOptions& o, const RunControl& control) {
  StatusOr<DenoiseResult> r = Status(StatusCode::kInternal, "unknown method");
  switch (o.method) {
    case Method::kNtf: return denoise_ntf(mesh, o.ntf, control);
    case Method::kLaplacian: r = denoise_laplacian(mesh, o.laplacian, control); break;
    case Method::kTaubin: r = denoise_taubin(mesh, o.taubin, control); break;
    case Method::kAmcf: r = denoise_amcf(mesh, o.amcf, control); break;
    case Method::kFnf: r = denoise_fnf(mesh, o.fnf, control); break;
    case Method::kBilateralNormal: r = denoise_bilateral_normal(mesh, o.bilateral, control); break;
    case Method::kGuidedNormal: r = denoise_guided_normal(mesh, o.guided, control); break;
    case Method::kAdaptive: r = denoise_adaptive(mesh, o.adaptive, control); break;
  }
  if (!r.ok()) return r;
  if (control.cancelled()) return Status(StatusCode::kCancelled, "cancelled");
  DenoiseResult& result = r.value();
  const auto t0 = std::chrono::steady_clock::now();
  result.saliency = compute_saliency(result.mesh, o.saliency_crease_angle_deg, control.threads);  // §5
  result.seconds.saliency = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  result.seconds.total += result.seconds.saliency;
  control.report("saliency", 1, 1);
  return r;
}

}  // namespace md
