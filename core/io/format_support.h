// Internal to io: what the format writers share (io/formats/*.cpp).
#pragma once

#include <utility>
#include <vector>

#include "io/mesh_io.h"
#include "io/raw_attribute.h"

namespace md {

// All parts as one mesh (indices offset), for formats that hold a single mesh.
std::pair<TriMesh, PartOutput> concatenate(const std::vector<TriMesh>& parts,
                                           const std::vector<PartOutput>& outputs);

// The input's own attributes when the document has one part (a one-mesh format can keep them),
// else null.
const std::vector<RawAttribute>* single_part_attributes(const MeshDocument& doc, bool& had_normals);

// A one-mesh document of `format` (OFF, PLY, OBJ: no state for the writer).
StatusOr<MeshDocument> plain_document(StatusOr<TriMesh> mesh, MeshFormat format);

}  // namespace md
