// laplacian: uniform Laplacian smoothing, Eq. 2 (ALGORITHM.md §6); the shrinking baseline.
#include "denoise/method_registry.h"
#include "denoise/methods.h"

namespace md {

extern const MethodSpec k_laplacian_method;
const MethodSpec k_laplacian_method = {
    "laplacian",
    "uniform Laplacian smoothing (Eq. 2 of the paper); shrinks",
    false,
    {crease_angle_param("saliency of the output: edges bent more than this are creases"),
     {"iterations", ParamType::kInteger, double(LaplacianOptions{}.iterations), 0, 1000, false, false,
      "steps", "smoothing steps"},
     {"lambda", ParamType::kNumber, LaplacianOptions{}.lambda, 0, 1, true, false, "",
      "step towards the neighbours' mean"}},
    {},
    [](const TriMesh& mesh, const ParamValues& p, const RunControl& c) {
      LaplacianOptions o;
      o.iterations = static_cast<int>(p.at("iterations"));
      o.lambda = p.at("lambda");
      return denoise_laplacian(mesh, o, c);
    },
    {},
};

}  // namespace md
