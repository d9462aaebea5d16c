#include "denoise/ntf_options.h"

#include <cmath>
#include <string>

namespace md {

double crease_epsilon(double crease_angle_deg) {
  const double half = 0.5 * crease_angle_deg * M_PI / 180.0;
  const double t = std::tan(half);
  return 1.0 / (t * t) - 1.0;  // inverse of Eq. 11
}

Status validate_options(const NtfOptions& o) {
  if (!(o.crease_angle_deg > 0.0 && o.crease_angle_deg < 180.0))
    return Unprocessable("crease_angle must be in (0, 180) degrees, got " +
                         std::to_string(o.crease_angle_deg));
  if (o.tensor_iterations < 0 || o.tensor_iterations > 100)
    return Unprocessable("tensor_iterations must be in [0, 100], got " + std::to_string(o.tensor_iterations));
  if (o.iterations < 0 || o.iterations > 10000)
    return Unprocessable("iterations must be in [0, 10000], got " + std::to_string(o.iterations));
  if (!(o.stop_tolerance >= 0.0 && o.stop_tolerance < 1.0))
    return Unprocessable("stop_tolerance must be in [0, 1), got " + std::to_string(o.stop_tolerance));
  return Status::Ok();
}

}  // namespace md
