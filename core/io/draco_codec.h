// Internal: Draco bitstreams to and from plain arrays (shared by .drc files and glTF's
// KHR_draco_mesh_compression). Decoding uses draco::Decoder, the part of Draco built for
// untrusted input; the results are checked against our limits before use.
#pragma once

#include <memory>
#include <string_view>

#include "io/gltf_model.h"

namespace draco {
class Mesh;
class PointAttribute;
}  // namespace draco

namespace md {

// Decodes a Draco mesh; point clouds are refused with a message.
StatusOr<std::unique_ptr<draco::Mesh>> decode_draco_mesh(std::string_view bytes, const ReadLimits& limits);

// Positions and triangles of a decoded mesh, in Draco's point order.
StatusOr<TriMesh> draco_positions_and_faces(const draco::Mesh& mesh);

// One attribute converted per point to `component_type` x `components` bytes.
StatusOr<RawAttribute> raw_from_draco(const draco::PointAttribute& attribute, std::size_t points,
                                      const std::string& semantic, int component_type, int components);

// The saliency attributes meshdenoise writes; the writers replace any the input had.
bool is_saliency_semantic(std::string_view semantic);

}  // namespace md
