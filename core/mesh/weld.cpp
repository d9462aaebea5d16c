#include "mesh/weld.h"

#include <algorithm>
#include <numeric>

namespace md {

WeldedMesh weld_by_position(const TriMesh& mesh) {
  const std::size_t n = mesh.vertex_count();
  // Sort indices by coordinates (ties by index) so equal positions are adjacent; the smallest
  // original index of each group decides the group's place in the welded order.
  std::vector<uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  auto less = [&](uint32_t a, uint32_t b) {
    const Vec3& p = mesh.positions[a];
    const Vec3& q = mesh.positions[b];
    if (p.x() != q.x()) return p.x() < q.x();
    if (p.y() != q.y()) return p.y() < q.y();
    if (p.z() != q.z()) return p.z() < q.z();
    return a < b;
  };
  std::sort(order.begin(), order.end(), less);

  std::vector<uint32_t> representative(n);  // original index -> first original index of its group
  for (std::size_t k = 0; k < n; ++k) {
    const bool same = k > 0 && mesh.positions[order[k]] == mesh.positions[order[k - 1]];
    representative[order[k]] = same ? representative[order[k - 1]] : order[k];
  }

  WeldedMesh out;
  out.to_welded.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (representative[i] == i) {
      out.to_welded[i] = static_cast<uint32_t>(out.mesh.positions.size());
      out.mesh.positions.push_back(mesh.positions[i]);
    } else {
      out.to_welded[i] = out.to_welded[representative[i]];  // representative < i: already set
    }
  }
  out.mesh.triangles.reserve(mesh.face_count());
  for (const Triangle& t : mesh.triangles)
    out.mesh.triangles.push_back({out.to_welded[t[0]], out.to_welded[t[1]], out.to_welded[t[2]]});
  return out;
}

}  // namespace md
