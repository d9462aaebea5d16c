// The per-vertex output of ALGORITHM.md §5, as the denoisers compute it and the writers store it.
#pragma once

#include <cstdint>
#include <vector>

#include "mesh/tri_mesh.h"

namespace md {

// Feature class of a vertex (ALGORITHM.md §3.2 and §5); the byte values are the glTF
// `_FEATURE_CLASS` values.
enum class FeatureClass : uint8_t { kSurface = 0, kCrease = 1, kCorner = 2, kNone = 255 };

// Per-vertex output of ALGORITHM.md §5, computed on the output mesh.
struct VertexSaliency {
  std::vector<Vec3> saliency;         // (S_Su, S_Cr, S_Co) of Eq. 9, without epsilon
  std::vector<FeatureClass> classes;  // Eq. 10 with the run's crease angle
  std::vector<Vec3> directions;       // surface: normal E1; crease: E3; corner/none: 0
};

}  // namespace md
