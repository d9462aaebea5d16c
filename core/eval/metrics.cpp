#include "eval/metrics.h"

#include <algorithm>
#include <cmath>

#include "eval/surface_distance.h"
#include "mesh/adjacency.h"
#include "mesh/interior_edges.h"

namespace md {

namespace {

constexpr double kDeg = 180.0 / M_PI;

double angle_deg(const Vec3& a, const Vec3& b) { return std::acos(std::clamp(a.dot(b), -1.0, 1.0)) * kDeg; }

// One-sided distances from `points` to `surface`: mean and max.
std::pair<double, double> one_sided(const std::vector<Vec3>& points, const TriMesh& surface, double within,
                                    std::size_t* count_within) {
  const SurfaceDistance tree(surface);
  double sum = 0, max = 0;
  for (const Vec3& p : points) {
    const double d = tree.distance(p);
    sum += d;
    max = std::max(max, d);
    if (count_within && d <= within) ++*count_within;
  }
  return {points.empty() ? 0.0 : sum / static_cast<double>(points.size()), max};
}

// Dihedral errors: interior edges of G (two faces), split by G's dihedral angle at 30 degrees.
void dihedral_errors(const TriMesh& result, const TriMesh& truth, const Adjacency& adj, QualityFigures& q) {
  const std::vector<Vec3> nr = face_normals(result), ng = face_normals(truth);
  double crease_sum = 0, other_sum = 0;
  std::size_t crease_n = 0, other_n = 0;
  for_each_interior_edge(truth, adj, [&](uint32_t, uint32_t, uint32_t f0, uint32_t f1) {
    const double g = angle_deg(ng[f0], ng[f1]);
    const double err = std::abs(angle_deg(nr[f0], nr[f1]) - g);
    if (g > 30.0) {
      crease_sum += err;
      ++crease_n;
    } else {
      other_sum += err;
      ++other_n;
    }
  });
  q.crease_mae_deg = crease_n ? crease_sum / static_cast<double>(crease_n) : 0.0;
  q.noncrease_mae_deg = other_n ? other_sum / static_cast<double>(other_n) : 0.0;
}

}  // namespace

double mean_normal_error_deg(const TriMesh& result, const TriMesh& truth) {
  const std::vector<Vec3> a = face_normals(result);
  const std::vector<Vec3> b = face_normals(truth);
  if (a.empty() || a.size() != b.size()) return NAN;
  double sum = 0.0;
  for (std::size_t f = 0; f < a.size(); ++f) sum += angle_deg(a[f], b[f]);
  return sum / static_cast<double>(a.size());
}

double volume_change_pct(const TriMesh& result, const TriMesh& truth) {
  const double reference = signed_volume(truth);
  return (signed_volume(result) - reference) / reference * 100.0;
}

QualityFigures evaluate_quality(const TriMesh& result, const TriMesh& truth) {
  QualityFigures q;
  const std::vector<Vec3> nr = face_normals(result), ng = face_normals(truth);
  double sum = 0;
  for (std::size_t f = 0; f < ng.size(); ++f) {
    const double a = angle_deg(nr[f], ng[f]);
    sum += a;
    q.ea_max_deg = std::max(q.ea_max_deg, a);
    if (a > 90.0) ++q.flipped_faces;
  }
  q.ea_deg = ng.empty() ? 0.0 : sum / static_cast<double>(ng.size());
  Eigen::AlignedBox3d box;
  for (const Vec3& p : truth.positions) box.extend(p);
  const double diag = box.diagonal().norm(), scale = box.sizes().maxCoeff();
  const auto [ev, ev_max] = one_sided(result.positions, truth, 0.0, nullptr);
  std::size_t within = 0;
  const auto [gt, gt_max] = one_sided(truth.positions, result, 0.001 * scale, &within);
  q.ev = ev / diag;
  q.ev_gt2res = gt / diag;
  q.hd_sym = std::max(ev_max, gt_max) / diag;
  q.frac_gt_within = truth.positions.empty() ? 0.0 : double(within) / double(truth.positions.size());
  const Adjacency adj = build_adjacency(truth);
  q.volume_change_pct = is_closed(adj) ? volume_change_pct(result, truth) : NAN;
  dihedral_errors(result, truth, adj, q);
  return q;
}

}  // namespace md
