// Internal: what a Draco stream declares before Draco allocates for it. Draco's decoder sizes
// its connectivity tables from the face and vertex counts at the start of the stream and only
// then finds the stream too short: a 61-byte file that claims 858 million faces makes it use
// 20 GB (google/draco#1169, open). So the counts are read here first, the way Draco reads them
// (header, optional metadata, the connectivity preamble of the sequential and Edgebreaker
// decoders, every bitstream version 1.0-2.2), and checked against the limits and the bytes.
#pragma once

#include <cstdint>
#include <string_view>

#include "io/read_limits.h"
#include "util/status.h"

namespace md {

struct DracoDeclared {
  int version_major = 0, version_minor = 0;
  bool mesh = false;          // encoder type 1 (triangular mesh); else a point cloud
  bool edgebreaker = false;   // encoder method 1; else sequential
  uint64_t faces = 0;         // as declared
  uint64_t vertices = 0;      // points (sequential) or encoded vertices (Edgebreaker)
  std::size_t remaining = 0;  // bytes after the counts
};

// The declared counts; an error when the stream ends or is malformed before them.
StatusOr<DracoDeclared> read_draco_declared(std::string_view bytes);

// kLimitExceeded when the declared counts exceed `limits` (max_vertices, max_triangles, and
// max_draco_elements_per_byte times the bytes after the counts).
Status check_draco_declared(std::string_view bytes, const ReadLimits& limits);

}  // namespace md
