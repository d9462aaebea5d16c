// Limits every reader enforces before it allocates for what a file declares.
#pragma once

#include <cstddef>
#include <cstdint>

namespace md {

struct ReadLimits {
  std::size_t max_vertices = 50'000'000;    // per file, after triangulation of polygons
  std::size_t max_triangles = 100'000'000;  // per file
  std::size_t max_json_bytes = 64u << 20;   // glTF JSON chunk
  int max_json_depth = 64;                  // nesting of the glTF JSON
  // Draco: declared faces/vertices per byte of stream at most (0 = unchecked, for streams we
  // wrote ourselves). Draco's best case, a flat regular grid at 1-bit quantisation, packs about
  // 1000 faces in a byte; scans are near 1. See io/draco_header.h.
  std::size_t max_draco_elements_per_byte = 1024;

  // At most `vertices` vertices, and the triangles a mesh of that many can sensibly have (a
  // closed mesh has about two per vertex; four leaves room for seams split in the file).
  void limit_vertices(std::size_t vertices) {
    max_vertices = vertices;
    max_triangles = 4 * vertices;
  }
};

}  // namespace md
