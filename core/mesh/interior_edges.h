// Every interior edge (two faces) of a mesh once, with its two faces.
#pragma once

#include <cstdint>

#include "mesh/adjacency.h"
#include "mesh/tri_mesh.h"

namespace md {

// Calls visit(i, j, face0, face1) for each edge {i, j}, i < j, that has exactly two faces.
template <typename Visit>
void for_each_interior_edge(const TriMesh& mesh, const Adjacency& adj, Visit visit) {
  for (std::size_t i = 0; i < mesh.vertex_count(); ++i) {
    for (uint32_t s = adj.neighbor_offsets[i]; s < adj.neighbor_offsets[i + 1]; ++s) {
      const uint32_t j = adj.neighbors[s];
      if (j < i || adj.edge_face_count[s] != 2) continue;
      uint32_t faces[2], n = 0;
      for (uint32_t fs = adj.face_offsets[i]; fs < adj.face_offsets[i + 1] && n < 2; ++fs) {
        const Triangle& t = mesh.triangles[adj.face_ids[fs]];
        if (t[0] == j || t[1] == j || t[2] == j) faces[n++] = adj.face_ids[fs];
      }
      if (n == 2) visit(static_cast<uint32_t>(i), j, faces[0], faces[1]);
    }
  }
}

}  // namespace md
