// Exact distance from points to a triangle surface, with an AABB tree over the triangles
// (median split, built once; queries descend nearest box first and prune by box distance).
#pragma once

#include <vector>

#include "mesh/tri_mesh.h"

namespace md {

// Squared distance from p to triangle (a, b, c) (closest-point regions of Ericson, RTCD 5.1.5).
double point_triangle_distance_sq(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

class SurfaceDistance {
 public:
  explicit SurfaceDistance(const TriMesh& surface);
  double distance(const Vec3& p) const;  // to the nearest triangle

 private:
  struct Node {
    Eigen::AlignedBox3d box;
    uint32_t first = 0, count = 0;  // leaf: triangles order_[first, first+count)
    int32_t left = -1, right = -1;
  };
  int build(uint32_t first, uint32_t count);
  const TriMesh& surface_;
  std::vector<uint32_t> order_;
  std::vector<Vec3> centroids_;
  std::vector<Node> nodes_;
};

}  // namespace md
