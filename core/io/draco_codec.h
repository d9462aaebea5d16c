// Internal: Draco bitstreams to and from plain arrays (shared by .drc files and glTF's
// KHR_draco_mesh_compression). Decoding uses draco::Decoder, the part of Draco built for
// untrusted input; the results are checked against our limits before use.
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "io/mesh_io.h"
#include "io/raw_attribute.h"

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

// A .drc file's attributes besides POSITION (and NORMAL, which is recomputed).
struct DracoState : DocumentState {
  std::vector<RawAttribute> attributes;
  bool had_normals = false;

  const std::vector<RawAttribute>& attributes_of(std::size_t, bool& normals) const override {
    normals = had_normals;
    return attributes;
  }
};

// Encodes one primitive for KHR_draco_mesh_compression or a .drc file; returns the stream and,
// per semantic, the Draco attribute unique id. With `decoded_layout` (glTF, whose accessors must
// describe the decoded data) it decodes the stream once for `decoded_points`, the vertex count a
// decoder will produce, and the position bounds; a .drc file needs only the bytes.
struct DracoEncoded {
  std::string bytes;
  std::vector<std::pair<std::string, int>> attribute_ids;
  std::size_t decoded_points = 0;
  Vec3 position_min, position_max;
};
struct DracoInputAttribute {
  std::string semantic;
  const RawAttribute* raw = nullptr;  // or:
  const std::vector<Vec3>* vec3 = nullptr;
};
StatusOr<DracoEncoded> encode_draco_primitive(const std::vector<Vec3>& positions,
                                              const std::vector<Triangle>& triangles,
                                              const std::vector<DracoInputAttribute>& attributes,
                                              const WriteOptions& options, bool decoded_layout);

// The attributes a Draco-compressed part carries, in the order the encoder takes them:
// [NORMAL of the new positions], the input's own (but old saliency), _SALIENCY, _FEATURE_CLASS,
// _PRINCIPAL_DIR. Holds what list() points into, so it is neither copied nor moved.
class DracoPartAttributes {
 public:
  DracoPartAttributes(const TriMesh& part, const std::vector<RawAttribute>& kept, bool with_normals,
                      const PartOutput& output);
  DracoPartAttributes(const DracoPartAttributes&) = delete;
  DracoPartAttributes& operator=(const DracoPartAttributes&) = delete;
  const std::vector<DracoInputAttribute>& list() const { return list_; }

 private:
  std::vector<Vec3> normals_;
  RawAttribute classes_;
  std::vector<DracoInputAttribute> list_;
};

// .drc reading and writing (drc_io.cpp).
StatusOr<MeshDocument> read_drc(std::string_view bytes, const ReadLimits& limits);
// A document of any format as .drc: one part with its own attributes, or all parts as one mesh.
StatusOr<std::string> write_drc_document(const MeshDocument& doc, const std::vector<PartOutput>& outputs,
                                         const WriteOptions& options);
StatusOr<std::string> write_drc(const TriMesh& mesh, const std::vector<RawAttribute>& attributes,
                                bool write_normals, const PartOutput& output, const WriteOptions& options);

}  // namespace md
