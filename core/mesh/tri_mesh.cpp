#include "mesh/tri_mesh.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "mesh/adjacency.h"

namespace md {

Status validate_mesh(const TriMesh& mesh, MeshReport* report) {
  const std::size_t n = mesh.vertex_count();
  if (mesh.face_count() == 0) return Unprocessable("the mesh has no triangles");
  for (std::size_t i = 0; i < n; ++i) {
    if (!mesh.positions[i].allFinite())
      return InvalidInput("vertex " + std::to_string(i) + " has a NaN or infinite coordinate");
    // Every output format but OFF/PLY/OBJ stores 32-bit floats (glTF, Draco).
    if (mesh.positions[i].cwiseAbs().maxCoeff() > std::numeric_limits<float>::max())
      return InvalidInput("vertex " + std::to_string(i) +
                          " has a coordinate beyond the 32-bit float range (3.4e38)");
  }
  for (std::size_t f = 0; f < mesh.face_count(); ++f) {
    for (uint32_t v : mesh.triangles[f]) {
      if (v >= n)
        return InvalidInput("triangle " + std::to_string(f) + " refers to vertex " + std::to_string(v) +
                            " but the mesh has " + std::to_string(n) + " vertices");
    }
  }
  // Degenerate triangles are kept (ALGORITHM.md §7), but a mesh of nothing else has no surface:
  // no normal to filter, and Draco refuses to store it.
  auto has_area = [&](const Triangle& t) {
    const Vec3& a = mesh.positions[t[0]];
    return (mesh.positions[t[1]] - a).cross(mesh.positions[t[2]] - a).squaredNorm() > 0.0;
  };
  if (std::none_of(mesh.triangles.begin(), mesh.triangles.end(), has_area))
    return Unprocessable(
        "every triangle has zero area (repeated or collinear corners): there is no surface to denoise");
  if (report == nullptr) return Status::Ok();

  MeshReport r;
  r.vertices = n;
  r.faces = mesh.face_count();
  r.degenerate_faces = static_cast<std::size_t>(std::count_if(
      mesh.triangles.begin(), mesh.triangles.end(), [&](const Triangle& t) { return !has_area(t); }));
  const Adjacency adj = build_adjacency(mesh);
  for (std::size_t v = 0; v < n; ++v) {
    if (adj.face_offsets[v] == adj.face_offsets[v + 1]) ++r.isolated_vertices;
    for (uint32_t s = adj.neighbor_offsets[v]; s < adj.neighbor_offsets[v + 1]; ++s) {
      if (adj.neighbors[s] < v) continue;  // count each undirected edge once
      if (adj.edge_face_count[s] == 1) ++r.boundary_edges;
      if (adj.edge_face_count[s] > 2) ++r.nonmanifold_edges;
    }
  }
  *report = r;
  return Status::Ok();
}

double bounding_box_diagonal(const std::vector<Vec3>& positions) {
  if (positions.empty()) return 0.0;
  Vec3 lo = positions[0], hi = positions[0];
  for (const Vec3& p : positions) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return (hi - lo).norm();
}

double mean_edge_length(const TriMesh& mesh) {
  if (mesh.triangles.empty()) return 0.0;
  double sum = 0.0;
  for (const Triangle& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) sum += (mesh.positions[t[(k + 1) % 3]] - mesh.positions[t[k]]).norm();
  }
  return sum / (3.0 * static_cast<double>(mesh.triangles.size()));
}

double signed_volume(const TriMesh& mesh) {
  double six_volume = 0.0;
  for (const Triangle& t : mesh.triangles)
    six_volume += mesh.positions[t[0]].dot(mesh.positions[t[1]].cross(mesh.positions[t[2]]));
  return six_volume / 6.0;
}

std::vector<Vec3> face_normals(const TriMesh& mesh) {
  std::vector<Vec3> normals(mesh.face_count(), Vec3::Zero());
  for (std::size_t f = 0; f < mesh.face_count(); ++f) {
    const Triangle& t = mesh.triangles[f];
    const Vec3 c =
        (mesh.positions[t[1]] - mesh.positions[t[0]]).cross(mesh.positions[t[2]] - mesh.positions[t[0]]);
    const double len = c.norm();
    if (len > 0.0) normals[f] = c / len;
  }
  return normals;
}

std::vector<Vec3> vertex_normals_by_index(const TriMesh& mesh) {
  std::vector<Vec3> normals(mesh.vertex_count(), Vec3::Zero());
  for (const Triangle& t : mesh.triangles) {
    // The unnormalised cross product is twice the area times the unit normal.
    const Vec3 c =
        (mesh.positions[t[1]] - mesh.positions[t[0]]).cross(mesh.positions[t[2]] - mesh.positions[t[0]]);
    for (uint32_t v : t) normals[v] += c;
  }
  for (Vec3& n : normals) {
    const double len = n.norm();
    n = len > 0.0 ? Vec3(n / len) : Vec3(0.0, 0.0, 1.0);  // unused or degenerate copies get +Z
  }
  return normals;
}

}  // namespace md
