// fnf: the face-normal-field vertex update of Eq. 6 from normals bilateral-filtered once (ALGORITHM.md §6).
#include "denoise/method_registry.h"
#include "denoise/methods.h"

namespace md {

extern const MethodSpec k_fnf_method;
const MethodSpec k_fnf_method = {
    "fnf",
    "face-normal-field vertex update from bilateral-filtered normals (Eq. 6)",
    false,
    {crease_angle_param("saliency of the output: edges bent more than this are creases"),
     {"iterations", ParamType::kInteger, double(FnfOptions{}.iterations), 0, 1000, false, false, "steps",
      "vertex updates with the filtered normals held fixed"},
     {"normal_passes", ParamType::kInteger, double(FnfOptions{}.normal_passes), 0, 100, false, false,
      "passes", "bilateral face-normal filtering passes before the updates"},
     {"sigma_s", ParamType::kNumber, FnfOptions{}.sigma_s, 0, 2, true, false, "",
      "range sigma on |n_f - n_g|"},
     {"step", ParamType::kNumber, FnfOptions{}.step, 0, 1, true, false, "", "k of Eq. 6"}},
    {},
    [](const TriMesh& mesh, const ParamValues& p, const RunControl& c) {
      FnfOptions o;
      o.iterations = static_cast<int>(p.at("iterations"));
      o.normal_passes = static_cast<int>(p.at("normal_passes"));
      o.sigma_s = p.at("sigma_s");
      o.step = p.at("step");
      return denoise_fnf(mesh, o, c);
    },
    {},
};

}  // namespace md
