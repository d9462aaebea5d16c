// OFF, OBJ and PLY (ASCII and binary) readers and writers for plain triangle meshes.
// Polygons are fan-triangulated on input (ALGORITHM.md §7); other per-vertex data is ignored.
#pragma once

#include <string>
#include <string_view>

#include "io/read_limits.h"
#include "mesh/tri_mesh.h"
#include "util/status.h"

namespace md {

StatusOr<TriMesh> read_off(std::string_view bytes, const ReadLimits& limits = {});
StatusOr<TriMesh> read_obj(std::string_view bytes, const ReadLimits& limits = {});
StatusOr<TriMesh> read_ply(std::string_view bytes, const ReadLimits& limits = {});

std::string write_off(const TriMesh& mesh);
std::string write_obj(const TriMesh& mesh);
std::string write_ply(const TriMesh& mesh);  // binary little-endian, double coordinates

// Shortest decimal text that reads back to the same double.
void append_double(std::string& out, double value);

}  // namespace md
