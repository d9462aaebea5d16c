// taubin: lambda|mu smoothing (Taubin, SIGGRAPH 1995), alternating shrinking and inflating steps.
#include "denoise/method_registry.h"
#include "denoise/methods.h"

namespace md {

extern const MethodSpec k_taubin_method;
const MethodSpec k_taubin_method = {
    "taubin",
    "Taubin lambda|mu smoothing (SIGGRAPH 1995)",
    false,
    {crease_angle_param("saliency of the output: edges bent more than this are creases"),
     {"iterations", ParamType::kInteger, double(TaubinOptions{}.iterations), 0, 1000, false, false, "pairs",
      "lambda|mu step pairs"},
     {"lambda", ParamType::kNumber, TaubinOptions{}.lambda, 0, 1, true, false, "", "shrinking step"},
     {"mu", ParamType::kNumber, TaubinOptions{}.mu, -1, 0, false, true, "", "inflating step, below -lambda"}},
    {},
    [](const TriMesh& mesh, const ParamValues& p, const RunControl& c) {
      TaubinOptions o;
      o.iterations = static_cast<int>(p.at("iterations"));
      o.lambda = p.at("lambda");
      o.mu = p.at("mu");
      return denoise_taubin(mesh, o, c);
    },
    [](const ParamValues& p) {
      if (p.at("mu") < -p.at("lambda")) return Status::Ok();
      return Unprocessable(
          "taubin needs mu < -lambda (the inflating step larger than the shrinking one), got lambda " +
          std::to_string(p.at("lambda")) + " and mu " + std::to_string(p.at("mu")));
    },
};

}  // namespace md
