// Parameters of the normal-tensor denoiser (Tsuchie & Higashi 2012, ALGORITHM.md §4.7).
#pragma once

#include "util/status.h"

namespace md {

struct NtfOptions {
  // Crease angle phi in degrees (Eq. 11): two faces meeting at more than phi make a crease.
  // The classification weight is epsilon = 1/tan^2(phi/2) - 1 (10 degrees: 129.646). Range (0, 180).
  double crease_angle_deg = 10.0;
  // T: Jacobi passes of tensor smoothing (Eq. 17) per outer iteration. Range [0, 100].
  int tensor_iterations = 3;
  // N: outer iterations (Algorithm 1); each moves every free vertex once. Range [0, 10000].
  int iterations = 40;
  // Optional early stop when c_n (mean displacement of the last iteration) falls below this
  // fraction of the mean edge length. 0 = off, the paper's fixed iteration count.
  double stop_tolerance = 0.0;
};

// epsilon of Eq. 10 from the crease angle phi (inverse of Eq. 11).
double crease_epsilon(double crease_angle_deg);

// Range checks with a message naming the field; used before any work starts.
Status validate_options(const NtfOptions& options);

}  // namespace md
