// Internal to the glTF reader and writer: the tinygltf model and what was extracted from it
// (Draco internals are in draco_codec.h, the format-neutral attribute in raw_attribute.h).
// tinygltf is compiled once, in gltf_tinygltf.cpp, with the macros set on meshdenoise_io (no
// Draco inside tinygltf, no image decoding, no file system): include it only through here.
#pragma once

#include <tiny_gltf.h>

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "io/mesh_io.h"
#include "io/raw_attribute.h"

namespace md {

struct GltfPrimitiveRef {
  int mesh = -1;
  int primitive = -1;
  bool had_normals = false;
  bool indexed = true;                   // non-indexed TRIANGLES primitives stay non-indexed
  bool rewrite_indices = false;          // strips/fans (now triangles), Draco input, synthetic scenes
  std::vector<RawAttribute> attributes;  // every attribute but POSITION and NORMAL (saliency
                                         // ones from an earlier run are kept here, not rewritten)
};

struct GltfState : DocumentState {
  tinygltf::Model model;
  std::vector<GltfPrimitiveRef> refs;  // one per MeshDocument part, same order

  const std::vector<RawAttribute>& attributes_of(std::size_t part, bool& had_normals) const override {
    had_normals = refs[part].had_normals;
    return refs[part].attributes;
  }
};

// The JSON of a .glb (its first chunk) or of a .gltf (all of it), bounds-checked.
StatusOr<std::string_view> json_text(std::string_view bytes, bool binary);
// The same container with `doc` as its JSON (GLB: a new JSON chunk, other chunks kept).
std::string replace_json(std::string_view bytes, bool binary, std::string_view old_json,
                         const nlohmann::json& doc);

// glTF reading and writing (gltf_reader.cpp, gltf_writer.cpp).
StatusOr<MeshDocument> read_gltf(std::string_view bytes, bool binary, const ReadLimits& limits);
// A document of any format as glTF: its own scene when it was glTF, else a one-mesh scene.
StatusOr<std::string> write_gltf_document(const MeshDocument& doc, const std::vector<PartOutput>& outputs,
                                          const WriteOptions& options);
StatusOr<std::string> write_gltf(const GltfState& state, const std::vector<TriMesh>& parts,
                                 const std::vector<PartOutput>& outputs, const WriteOptions& options);
// Drops the accessors nothing refers to, then the bufferViews nothing refers to, and packs each
// buffer to the views it keeps (indices renumbered, each view's offset kept modulo 4). Returns
// false, changing nothing, when the model has an extension we do not know, which might refer
// to an accessor or view by index (gltf_prune.cpp).
bool drop_unreferenced_data(tinygltf::Model& model);
// A one-mesh scene around `mesh`, for writing OFF/PLY/OBJ/DRC input as glTF.
GltfState make_single_mesh_state(std::vector<RawAttribute> attributes, bool had_normals);
// Bounds-checked accessor reading. Normalised integers are dequantised (KHR_mesh_quantization).
StatusOr<std::vector<Vec3>> read_positions(const tinygltf::Model& model, int accessor,
                                           const ReadLimits& limits);
StatusOr<std::vector<uint32_t>> read_indices(const tinygltf::Model& model, int accessor,
                                             std::size_t vertex_count, const ReadLimits& limits);
StatusOr<RawAttribute> read_raw_attribute(const tinygltf::Model& model, const std::string& semantic,
                                          int accessor, const ReadLimits& limits);

// KHR_draco_mesh_compression of one primitive: decoded with draco::Decoder after bounds checks.
struct DracoPrimitive {
  TriMesh mesh;
  std::vector<RawAttribute> attributes;  // all but POSITION and NORMAL, typed as their accessors say
  bool had_normals = false;
};
StatusOr<DracoPrimitive> decode_draco_primitive(const tinygltf::Model& model,
                                                const tinygltf::Primitive& primitive,
                                                const ReadLimits& limits);

}  // namespace md
