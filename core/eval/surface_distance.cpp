#include "eval/surface_distance.h"

#include <algorithm>
#include <numeric>

namespace md {

double point_triangle_distance_sq(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return ap.squaredNorm();  // vertex a
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return bp.squaredNorm();  // vertex b
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (a + d1 / (d1 - d3) * ab)).squaredNorm();  // edge ab
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return cp.squaredNorm();  // vertex c
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (a + d2 / (d2 - d6) * ac)).squaredNorm();  // edge ac
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return (p - (b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b))).squaredNorm();  // edge bc
  const double denom = va + vb + vc;
  if (!(denom > 0)) {  // degenerate triangle: nearest of its edges
    return std::min({point_triangle_distance_sq(p, a, b, b), point_triangle_distance_sq(p, b, c, c),
                     point_triangle_distance_sq(p, a, c, c)});
  }
  return (p - (a + ab * (vb / denom) + ac * (vc / denom))).squaredNorm();  // interior
}

SurfaceDistance::SurfaceDistance(const TriMesh& surface) : surface_(surface) {
  order_.resize(surface.face_count());
  std::iota(order_.begin(), order_.end(), 0u);
  centroids_.resize(surface.face_count());
  for (std::size_t f = 0; f < surface.face_count(); ++f) {
    const Triangle& t = surface.triangles[f];
    centroids_[f] = (surface.positions[t[0]] + surface.positions[t[1]] + surface.positions[t[2]]) / 3.0;
  }
  nodes_.reserve(2 * surface.face_count() / 4 + 2);
  if (!order_.empty()) build(0, static_cast<uint32_t>(order_.size()));
}

int SurfaceDistance::build(uint32_t first, uint32_t count) {
  const int index = static_cast<int>(nodes_.size());
  nodes_.emplace_back();
  Eigen::AlignedBox3d box;
  for (uint32_t k = first; k < first + count; ++k)
    for (uint32_t v : surface_.triangles[order_[k]]) box.extend(surface_.positions[v]);
  nodes_[index].box = box;
  if (count <= 4) {
    nodes_[index].first = first;
    nodes_[index].count = count;
    return index;
  }
  int axis;
  box.sizes().maxCoeff(&axis);
  const uint32_t mid = first + count / 2;
  std::nth_element(order_.begin() + first, order_.begin() + mid, order_.begin() + first + count,
                   [&](uint32_t a, uint32_t b) { return centroids_[a][axis] < centroids_[b][axis]; });
  const int left = build(first, count / 2);
  const int right = build(mid, count - count / 2);
  nodes_[index].left = left;
  nodes_[index].right = right;
  return index;
}

double SurfaceDistance::distance(const Vec3& p) const {
  if (nodes_.empty()) return INFINITY;
  double best = INFINITY;
  std::vector<int> stack = {0};
  while (!stack.empty()) {
    const Node& node = nodes_[stack.back()];
    stack.pop_back();
    if (node.box.squaredExteriorDistance(p) >= best) continue;
    if (node.left < 0) {
      for (uint32_t k = node.first; k < node.first + node.count; ++k) {
        const Triangle& t = surface_.triangles[order_[k]];
        best = std::min(best, point_triangle_distance_sq(p, surface_.positions[t[0]],
                                                         surface_.positions[t[1]], surface_.positions[t[2]]));
      }
      continue;
    }
    const double dl = nodes_[node.left].box.squaredExteriorDistance(p);
    const double dr = nodes_[node.right].box.squaredExteriorDistance(p);
    stack.push_back(dl < dr ? node.right : node.left);  // nearer child popped first
    stack.push_back(dl < dr ? node.left : node.right);
  }
  return std::sqrt(best);
}

}  // namespace md
