// ntf: the normal-tensor denoiser of Tsuchie & Higashi 2012 (ALGORITHM.md), the paper's method, one
// parameter away from the default (`method=ntf`).
#include "denoise/ntf.h"
#include "denoise/method_registry.h"

namespace md {

namespace {

NtfOptions ntf_options(const ParamValues& p) {
  NtfOptions o;
  o.crease_angle_deg = p.at("crease_angle");
  o.iterations = static_cast<int>(p.at("iterations"));
  o.tensor_iterations = static_cast<int>(p.at("tensor_iterations"));
  o.stop_tolerance = p.at("stop_tolerance");
  return o;
}

}  // namespace

extern const MethodSpec k_ntf_method;
const MethodSpec k_ntf_method = {
    "ntf",
    "normal-tensor denoising, Tsuchie & Higashi, Graphical Models 74 (2012); the paper's method, reproducing ALGORITHM.md",
    false,
    {crease_angle_param(
         "phi of Eq. 11: faces meeting at more than this make a crease (classification and saliency)"),
     {"iterations", ParamType::kInteger, double(NtfOptions{}.iterations), 0, 1000, false, false, "iterations",
      "N: outer iterations of Algorithm 1, each moving every free vertex once"},
     {"tensor_iterations", ParamType::kInteger, double(NtfOptions{}.tensor_iterations), 0, 100, false, false,
      "passes", "T: tensor smoothing passes (Eq. 17) per outer iteration"},
     {"stop_tolerance", ParamType::kNumber, NtfOptions{}.stop_tolerance, 0, 1, false, true,
      "x mean edge length",
      "stop early once an iteration moves the vertices less than this on average; 0 runs all N"}},
    {"tensors", "edges", "smoothing", "update"},
    [](const TriMesh& mesh, const ParamValues& p, const RunControl& c) {
      return denoise_ntf(mesh, ntf_options(p), c);
    },
    {},
};

}  // namespace md
