// The one mesh type of the core: an indexed triangle mesh as two flat arrays.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <vector>

#include "util/status.h"

namespace md {

using Vec3 = Eigen::Vector3d;
using Triangle = std::array<uint32_t, 3>;  // vertex indices, counter-clockwise seen from outside

struct TriMesh {
  std::vector<Vec3> positions;
  std::vector<Triangle> triangles;

  std::size_t vertex_count() const { return positions.size(); }
  std::size_t face_count() const { return triangles.size(); }
};

// What validate_mesh found. Errors stop processing; the counts are reported to the user.
struct MeshReport {
  std::size_t vertices = 0;
  std::size_t faces = 0;
  std::size_t degenerate_faces = 0;   // zero cross product (kept, weight 0: ALGORITHM.md §7)
  std::size_t boundary_edges = 0;     // edges with one incident face (their vertices stay fixed)
  std::size_t nonmanifold_edges = 0;  // edges with more than two faces (vertices stay fixed)
  std::size_t isolated_vertices = 0;  // referenced by no triangle (never moved)
};

// Checks what would make denoising meaningless or unsafe: no triangles, indices out of range,
// NaN/Inf coordinates. Fills `report` with the counts above (when non-null) on success.
Status validate_mesh(const TriMesh& mesh, MeshReport* report = nullptr);

// Axis-aligned bounding box diagonal length (0 for an empty mesh).
double bounding_box_diagonal(const std::vector<Vec3>& positions);

// Mean length of the triangle edges (each triangle side counted once per triangle).
double mean_edge_length(const TriMesh& mesh);

// Signed enclosed volume by the divergence theorem (meaningful for closed, oriented meshes).
double signed_volume(const TriMesh& mesh);

// Unit face normals; a degenerate face gets (0,0,0).
std::vector<Vec3> face_normals(const TriMesh& mesh);

// Per-vertex normals from the area-weighted normals of the triangles that reference each index.
// Split copies of one position get the normals of their own triangles, so hard edges stay hard.
std::vector<Vec3> vertex_normals_by_index(const TriMesh& mesh);

}  // namespace md
