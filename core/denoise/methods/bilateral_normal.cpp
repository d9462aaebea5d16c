// bilateral-normal: bilateral normal filtering (Zheng et al., IEEE TVCG 17(10) 2011), local scheme.
#include "denoise/method_registry.h"
#include "denoise/methods.h"

namespace md {

extern const MethodSpec k_bilateral_normal_method;
const MethodSpec k_bilateral_normal_method = {
    "bilateral-normal",
    "bilateral normal filtering (Zheng et al., IEEE TVCG 2011)",
    false,
    {crease_angle_param("saliency of the output: edges bent more than this are creases"),
     {"iterations", ParamType::kInteger, double(BilateralNormalOptions{}.normal_iterations), 0, 1000, false,
      false, "passes", "face-normal filtering iterations"},
     {"vertex_iterations", ParamType::kInteger, double(BilateralNormalOptions{}.vertex_iterations), 0, 1000,
      false, false, "steps", "vertex updates towards the filtered normals"},
     {"sigma_c", ParamType::kNumber, BilateralNormalOptions{}.sigma_c_multiple, 0, 10, true, false,
      "x mean adjacent centroid distance", "spatial sigma"},
     {"sigma_s", ParamType::kNumber, BilateralNormalOptions{}.sigma_s, 0, 2, true, false, "",
      "range sigma on |n_i - n_j|"}},
    {},
    [](const TriMesh& mesh, const ParamValues& p, const RunControl& c) {
      BilateralNormalOptions o;
      o.normal_iterations = static_cast<int>(p.at("iterations"));
      o.vertex_iterations = static_cast<int>(p.at("vertex_iterations"));
      o.sigma_c_multiple = p.at("sigma_c");
      o.sigma_s = p.at("sigma_s");
      return denoise_bilateral_normal(mesh, o, c);
    },
    {},
};

}  // namespace md
