#include "pipeline/spatial_order.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "mesh/adjacency.h"

namespace md {

double mean_edge_index_distance(const TriMesh& mesh) {
  double sum = 0;
  for (const Triangle& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) sum += std::abs(double(t[k]) - double(t[(k + 1) % 3]));
  return mesh.face_count() ? sum / (3.0 * double(mesh.face_count())) : 0.0;
}

namespace {

// Below this mean distance the neighbours of a vertex lie within a few hundred kilobytes of it
// (positions, normals, tensors at 24-72 bytes a vertex) and a sort gains nothing: on a 1M-triangle
// grid cube (written row by row) a space-filling-curve order was 1.5x slower than the file's own.
constexpr double kLocalEnough = 4096;

}  // namespace

// Vertices numbered in breadth-first order over the mesh's edges, from the lowest-numbered
// vertex of each connected part: the neighbours of a vertex are then within a ring or two of it,
// like the rows of a grid.
std::vector<uint32_t> breadth_first_remap(const TriMesh& mesh) {
  const Adjacency adj = build_adjacency(mesh, 0);
  const uint32_t n = static_cast<uint32_t>(mesh.vertex_count());
  std::vector<uint32_t> remap(n, UINT32_MAX), queue;
  queue.reserve(n);
  uint32_t next = 0;
  for (uint32_t seed = 0; seed < n; ++seed) {
    if (remap[seed] != UINT32_MAX) continue;
    remap[seed] = next++;
    queue.push_back(seed);
    for (std::size_t head = queue.size() - 1; head < queue.size(); ++head) {
      const uint32_t v = queue[head];
      for (uint32_t s = adj.neighbor_offsets[v]; s < adj.neighbor_offsets[v + 1]; ++s) {
        const uint32_t w = adj.neighbors[s];
        if (remap[w] != UINT32_MAX) continue;
        remap[w] = next++;
        queue.push_back(w);
      }
    }
  }
  return remap;
}

void sort_spatially(WeldedMesh& welded) {
  TriMesh& mesh = welded.mesh;
  const std::size_t n = mesh.vertex_count();
  if (n < 2 || mean_edge_index_distance(mesh) <= kLocalEnough) return;
  const std::vector<uint32_t> remap = breadth_first_remap(mesh);  // old vertex -> new vertex
  std::vector<Vec3> positions(n);
  for (std::size_t v = 0; v < n; ++v) positions[remap[v]] = mesh.positions[v];
  mesh.positions = std::move(positions);
  // Triangles by their first vertex in the new order (a counting sort: stable, O(F)).
  std::vector<uint32_t> start(n + 1, 0);
  for (Triangle& t : mesh.triangles) {
    t = {remap[t[0]], remap[t[1]], remap[t[2]]};
    ++start[std::min({t[0], t[1], t[2]}) + 1];
  }
  for (std::size_t v = 0; v < n; ++v) start[v + 1] += start[v];
  std::vector<Triangle> sorted(mesh.face_count());
  for (const Triangle& t : mesh.triangles) sorted[start[std::min({t[0], t[1], t[2]})]++] = t;
  mesh.triangles = std::move(sorted);
  for (uint32_t& w : welded.to_welded) w = remap[w];
}

}  // namespace md
