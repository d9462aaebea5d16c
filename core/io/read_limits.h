// Limits every reader enforces before it allocates for what a file declares.
#pragma once

#include <cstddef>
#include <cstdint>

namespace md {

struct ReadLimits {
  std::size_t max_vertices = 50'000'000;   // per file, after triangulation of polygons
  std::size_t max_triangles = 100'000'000; // per file
  std::size_t max_json_bytes = 64u << 20;  // glTF JSON chunk
  int max_json_depth = 64;                 // nesting of the glTF JSON
};

}  // namespace md
