// Welding by exact position: glTF exporters split vertices at UV seams and hard normals; the
// denoiser needs one vertex per surface point, the writer needs the original layout back.
#pragma once

#include <cstdint>
#include <vector>

#include "mesh/tri_mesh.h"

namespace md {

struct WeldedMesh {
  TriMesh mesh;                     // one vertex per distinct position
  std::vector<uint32_t> to_welded;  // original vertex index -> welded vertex index
};

// Vertices with bit-identical coordinates become one; the welded vertex order is the order of
// first appearance, so a mesh without duplicates comes back unchanged.
WeldedMesh weld_by_position(const TriMesh& mesh);

// Copies welded per-vertex values back to the original layout (copies get identical values).
template <typename T>
std::vector<T> scatter_to_original(const std::vector<T>& welded, const std::vector<uint32_t>& to_welded) {
  std::vector<T> out(to_welded.size());
  for (std::size_t i = 0; i < to_welded.size(); ++i) out[i] = welded[to_welded[i]];
  return out;
}

}  // namespace md
