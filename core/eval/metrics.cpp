#include "eval/metrics.h"

#include <algorithm>
#include <cmath>

namespace md {

double mean_normal_error_deg(const TriMesh& result, const TriMesh& truth) {
  const std::vector<Vec3> a = face_normals(result);
  const std::vector<Vec3> b = face_normals(truth);
  if (a.empty() || a.size() != b.size()) return NAN;
  double sum = 0.0;
  for (std::size_t f = 0; f < a.size(); ++f) sum += std::acos(std::clamp(a[f].dot(b[f]), -1.0, 1.0));
  return sum / static_cast<double>(a.size()) * 180.0 / M_PI;
}

double volume_change_pct(const TriMesh& result, const TriMesh& truth) {
  const double reference = signed_volume(truth);
  return (signed_volume(result) - reference) / reference * 100.0;
}

}  // namespace md
