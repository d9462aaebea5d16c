// amcf: anisotropic mean curvature flow, Eq. 5 (Hildebrandt & Polthier 2004; ALGORITHM.md §6).
#include "denoise/method_registry.h"
#include "denoise/methods.h"

namespace md {

extern const MethodSpec k_amcf_method;
const MethodSpec k_amcf_method = {
    "amcf",
    "anisotropic mean curvature flow (Hildebrandt & Polthier 2004)",
    false,
    {crease_angle_param(
         "phi: edges bent more than this are damped, lambda_e = 2|e| sin(phi/2); also the saliency"),
     {"iterations", ParamType::kInteger, double(AmcfOptions{}.iterations), 0, 1000, false, false, "steps",
      "flow steps"},
     {"step", ParamType::kNumber, AmcfOptions{}.step, 0, 1, true, false, "x mean edge length squared",
      "time step k of each flow step"}},
    {},
    [](const TriMesh& mesh, const ParamValues& p, const RunControl& c) {
      AmcfOptions o;
      o.crease_angle_deg = p.at("crease_angle");
      o.iterations = static_cast<int>(p.at("iterations"));
      o.step = p.at("step");
      return denoise_amcf(mesh, o, c);
    },
    {},
};

}  // namespace md
