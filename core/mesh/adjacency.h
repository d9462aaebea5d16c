// Immutable CSR adjacency of a TriMesh, built by count-then-fill in O(|V| + |F|).
#pragma once

#include <cstdint>
#include <vector>

#include "mesh/tri_mesh.h"

namespace md {

struct Adjacency {
  // Vertex -> incident faces: faces of v are face_ids[face_offsets[v] .. face_offsets[v+1]).
  std::vector<uint32_t> face_offsets;
  std::vector<uint32_t> face_ids;
  // Per face slot: which corner (0, 1 or 2) of triangles[face_ids[s]] v is, so that a per-corner
  // loop need not search the triangle for v (a face with a repeated index has a slot per corner).
  std::vector<uint8_t> face_corners;
  // Vertex -> neighbour vertices K_V(v), no duplicates, ascending; one slot per directed edge.
  std::vector<uint32_t> neighbor_offsets;
  std::vector<uint32_t> neighbors;
  // Per directed-edge slot: how many faces contain the undirected edge.
  std::vector<uint32_t> edge_face_count;
  // Per vertex: 1 if on a boundary or non-manifold edge (position held fixed, ALGORITHM.md §7).
  std::vector<uint8_t> fixed;

  std::size_t vertex_count() const { return face_offsets.empty() ? 0 : face_offsets.size() - 1; }
};

// Requires indices in range (validate_mesh). Self-edges of faces with repeated indices are skipped.
// `threads` as in parallel_for (0 = all); the result does not depend on it.
Adjacency build_adjacency(const TriMesh& mesh, int threads = 1);

// True when every edge has exactly two faces (no boundary, nothing non-manifold): the mesh
// encloses a volume.
bool is_closed(const Adjacency& adj);

}  // namespace md
