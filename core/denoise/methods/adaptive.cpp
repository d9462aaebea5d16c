// adaptive: our method (denoise/adaptive.h) and the service's default; every scale is measured on the mesh.
#include "denoise/adaptive.h"
#include "denoise/method_registry.h"

namespace md {

extern const MethodSpec k_adaptive_method;
const MethodSpec k_adaptive_method = {
    "adaptive",
    "bilateral normal filtering with every scale measured on the mesh: noise estimate, spike removal, no mixing "
    "across a bend the noise cannot explain, a wider range on coarse curved shapes without creases, open borders "
    "smoothed, discrepancy stop (sooner where the roughness is partly shape; at the smallest step where the "
    "rounds diverge), folded faces unfolded, what the noise cannot explain given back, volume restored; the default",
    true,
    {crease_angle_param("saliency of the output: edges bent more than this are creases"),
     {"iterations", ParamType::kInteger, double(AdaptiveOptions{}.max_outer_iterations), 0, 1000, false,
      false, "rounds",
      "upper bound on filter and update rounds; the discrepancy stop ends most runs earlier"},
     {"normal_passes", ParamType::kInteger, double(AdaptiveOptions{}.normal_passes), 0, 100, false, false,
      "passes", "bilateral face-normal passes per round"},
     {"vertex_passes", ParamType::kInteger, double(AdaptiveOptions{}.vertex_passes), 0, 100, false, false,
      "steps", "vertex updates per round"},
     {"sigma_s", ParamType::kNumber, AdaptiveOptions{}.sigma_s, 0, 2, true, false, "",
      "range sigma on |n_f - n_g| (widened towards 1 on coarse curved shapes without creases)"},
     {"discrepancy", ParamType::kNumber, AdaptiveOptions{}.discrepancy, 0, 10, true, false,
      "x estimated noise", "stop once the vertices have moved (RMS) this much"}},
    {},
    [](const TriMesh& mesh, const ParamValues& p, const RunControl& c) {
      AdaptiveOptions o;
      o.max_outer_iterations = static_cast<int>(p.at("iterations"));
      o.normal_passes = static_cast<int>(p.at("normal_passes"));
      o.vertex_passes = static_cast<int>(p.at("vertex_passes"));
      o.sigma_s = p.at("sigma_s");
      o.discrepancy = p.at("discrepancy");
      return denoise_adaptive(mesh, o, c);
    },
    {},
};

}  // namespace md
