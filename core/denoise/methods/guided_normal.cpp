// guided-normal: guided mesh normal filtering (Zhang et al., Pacific Graphics 2015).
#include "denoise/method_registry.h"
#include "denoise/methods.h"

namespace md {

extern const MethodSpec k_guided_normal_method;
const MethodSpec k_guided_normal_method = {
    "guided-normal",
    "guided mesh normal filtering (Zhang et al., Pacific Graphics 2015)",
    false,
    {crease_angle_param("saliency of the output: edges bent more than this are creases"),
     {"iterations", ParamType::kInteger, double(GuidedNormalOptions{}.normal_iterations), 0, 1000, false,
      false, "passes", "joint bilateral filtering iterations of the face normals"},
     {"vertex_iterations", ParamType::kInteger, double(GuidedNormalOptions{}.vertex_iterations), 0, 1000,
      false, false, "steps", "vertex updates towards the filtered normals"},
     {"radius", ParamType::kNumber, GuidedNormalOptions{}.radius_multiple, 0, 10, true, false,
      "x mean adjacent centroid distance", "neighbourhood radius of the filter"},
     {"sigma_c", ParamType::kNumber, GuidedNormalOptions{}.sigma_c_multiple, 0, 10, true, false,
      "x mean adjacent centroid distance", "spatial sigma"},
     {"sigma_s", ParamType::kNumber, GuidedNormalOptions{}.sigma_s, 0, 2, true, false, "",
      "range sigma on the guidance normals"}},
    {},
    [](const TriMesh& mesh, const ParamValues& p, const RunControl& c) {
      GuidedNormalOptions o;
      o.normal_iterations = static_cast<int>(p.at("iterations"));
      o.vertex_iterations = static_cast<int>(p.at("vertex_iterations"));
      o.radius_multiple = p.at("radius");
      o.sigma_c_multiple = p.at("sigma_c");
      o.sigma_s = p.at("sigma_s");
      return denoise_guided_normal(mesh, o, c);
    },
    {},
};

}  // namespace md
