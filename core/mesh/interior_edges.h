// Every interior edge (two faces) of a mesh once, with its two faces.
#pragma once

#include <cstdint>

#include "mesh/adjacency.h"
#include "mesh/tri_mesh.h"

namespace md {

// The two faces of the edge at slot s of vertex i's ring (adj.neighbors[s] = j), in face_ids
// order; false where the edge does not have exactly two faces.
inline bool faces_of_edge(const TriMesh& mesh, const Adjacency& adj, uint32_t i, uint32_t s,
                          uint32_t (&faces)[2]) {
  if (adj.edge_face_count[s] != 2) return false;
  const uint32_t j = adj.neighbors[s];
  uint32_t n = 0;
  for (uint32_t fs = adj.face_offsets[i]; fs < adj.face_offsets[i + 1] && n < 2; ++fs) {
    const Triangle& t = mesh.triangles[adj.face_ids[fs]];
    if (t[0] == j || t[1] == j || t[2] == j) faces[n++] = adj.face_ids[fs];
  }
  return n == 2;
}

// Calls visit(i, j, face0, face1) for each edge {i, j}, i < j, that has exactly two faces.
template <typename Visit>
void for_each_interior_edge(const TriMesh& mesh, const Adjacency& adj, Visit visit) {
  for (std::size_t i = 0; i < mesh.vertex_count(); ++i) {
    const auto v = static_cast<uint32_t>(i);
    for (uint32_t s = adj.neighbor_offsets[i]; s < adj.neighbor_offsets[i + 1]; ++s) {
      uint32_t faces[2];
      if (adj.neighbors[s] > v && faces_of_edge(mesh, adj, v, s, faces))
        visit(v, adj.neighbors[s], faces[0], faces[1]);
    }
  }
}

}  // namespace md
