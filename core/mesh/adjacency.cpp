#include "mesh/adjacency.h"

#include <algorithm>

namespace md {

namespace {

// Vertex -> faces, count then fill.
void build_vertex_faces(const TriMesh& mesh, Adjacency& adj) {
  const std::size_t n = mesh.vertex_count();
  adj.face_offsets.assign(n + 1, 0);
  for (const Triangle& t : mesh.triangles)
    for (uint32_t v : t) ++adj.face_offsets[v + 1];
  for (std::size_t v = 0; v < n; ++v) adj.face_offsets[v + 1] += adj.face_offsets[v];
  adj.face_ids.resize(adj.face_offsets[n]);
  std::vector<uint32_t> cursor(adj.face_offsets.begin(), adj.face_offsets.end() - 1);
  for (std::size_t f = 0; f < mesh.face_count(); ++f)
    for (uint32_t v : mesh.triangles[f]) adj.face_ids[cursor[v]++] = static_cast<uint32_t>(f);
}

// Vertex -> neighbours: each face corner offers its two other vertices; a per-vertex sort and
// unique over that small span removes the duplicates, then the spans are compacted in place.
void build_vertex_neighbors(const TriMesh& mesh, Adjacency& adj) {
  const std::size_t n = mesh.vertex_count();
  std::vector<uint32_t> candidates(2 * adj.face_ids.size());
  for (std::size_t v = 0; v < n; ++v) {
    uint32_t out = 2 * adj.face_offsets[v];
    for (uint32_t s = adj.face_offsets[v]; s < adj.face_offsets[v + 1]; ++s) {
      for (uint32_t u : mesh.triangles[adj.face_ids[s]])
        if (u != v) candidates[out++] = u;
    }
    std::sort(candidates.begin() + 2 * adj.face_offsets[v], candidates.begin() + out);
  }
  adj.neighbor_offsets.assign(n + 1, 0);
  adj.neighbors.clear();
  adj.neighbors.reserve(adj.face_ids.size() + n);
  for (std::size_t v = 0; v < n; ++v) {
    const uint32_t begin = 2 * adj.face_offsets[v];
    const uint32_t end = 2 * adj.face_offsets[v + 1];
    for (uint32_t s = begin; s < end; ++s) {
      if (candidates[s] == v) continue;  // faces with repeated indices
      if (adj.neighbors.size() > adj.neighbor_offsets[v] && adj.neighbors.back() == candidates[s]) continue;
      adj.neighbors.push_back(candidates[s]);
    }
    adj.neighbor_offsets[v + 1] = static_cast<uint32_t>(adj.neighbors.size());
  }
}

// Faces per undirected edge: faces of v that contain neighbour u (a gather over v's faces).
void count_edge_faces(const TriMesh& mesh, Adjacency& adj) {
  const std::size_t n = mesh.vertex_count();
  adj.edge_face_count.assign(adj.neighbors.size(), 0);
  adj.fixed.assign(n, 0);
  for (std::size_t v = 0; v < n; ++v) {
    for (uint32_t s = adj.neighbor_offsets[v]; s < adj.neighbor_offsets[v + 1]; ++s) {
      const uint32_t u = adj.neighbors[s];
      uint32_t count = 0;
      for (uint32_t fs = adj.face_offsets[v]; fs < adj.face_offsets[v + 1]; ++fs) {
        const Triangle& t = mesh.triangles[adj.face_ids[fs]];
        if (t[0] == u || t[1] == u || t[2] == u) ++count;
      }
      adj.edge_face_count[s] = count;
      if (count != 2) adj.fixed[v] = 1;
    }
  }
}

}  // namespace

Adjacency build_adjacency(const TriMesh& mesh) {
  Adjacency adj;
  build_vertex_faces(mesh, adj);
  build_vertex_neighbors(mesh, adj);
  count_edge_faces(mesh, adj);
  return adj;
}

bool is_closed(const Adjacency& adj) {
  return std::all_of(adj.edge_face_count.begin(), adj.edge_face_count.end(), [](uint32_t c) { return c == 2; });
}

}  // namespace md
