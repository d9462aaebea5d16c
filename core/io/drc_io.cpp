// Draco .drc files: one triangle mesh with its attributes; saliency is written as GENERIC
// attributes whose metadata `name` is _SALIENCY, _FEATURE_CLASS or _PRINCIPAL_DIR.
#include <draco/mesh/mesh.h>

#include <algorithm>
#include <cctype>

#include "io/draco_codec.h"
#include "io/format_support.h"

namespace md {

namespace {

int gltf_component_type(draco::DataType dt) {
  switch (dt) {
    case draco::DT_INT8:
      return kByte;
    case draco::DT_UINT8:
      return kUnsignedByte;
    case draco::DT_INT16:
      return kShort;
    case draco::DT_UINT16:
      return kUnsignedShort;
    case draco::DT_UINT32:
      return kUnsignedInt;
    case draco::DT_BOOL:
      return kUnsignedByte;
    default:
      return kFloat;  // int32, float64: stored as float
  }
}

// A generic attribute's metadata name as a glTF custom semantic: '_' first, then letters,
// digits and '_' only (the name is untrusted bytes; glTF JSON must be valid UTF-8), at most 64.
// Empty when nothing usable is left.
std::string custom_semantic(const std::string& name) {
  std::string out = "_";
  for (char c : name.substr(0, 64)) {
    if (std::isalnum(static_cast<unsigned char>(c)) || c == '_') out += c;
  }
  while (out.size() > 1 && out[1] == '_') out.erase(1, 1);
  return out.size() > 1 ? out : std::string();
}

// glTF-style name of a Draco attribute: TEXCOORD_n, COLOR_n, or the metadata name of a generic
// (unique among the attributes already named: `used`).
std::string semantic_name(const draco::Mesh& mesh, int att_id, int& texcoords, int& colors, int& generics,
                          const std::vector<RawAttribute>& used) {
  const draco::PointAttribute* att = mesh.attribute(att_id);
  switch (att->attribute_type()) {
    case draco::GeometryAttribute::TEX_COORD:
      return "TEXCOORD_" + std::to_string(texcoords++);
    case draco::GeometryAttribute::COLOR:
      return "COLOR_" + std::to_string(colors++);
    default:
      break;
  }
  const draco::AttributeMetadata* metadata = mesh.GetAttributeMetadataByAttributeId(att_id);
  std::string name;
  if (metadata != nullptr && metadata->GetEntryString("name", &name)) name = custom_semantic(name);
  auto taken = [&](const std::string& n) {
    return std::any_of(used.begin(), used.end(), [&](const RawAttribute& a) { return a.semantic == n; });
  };
  while (name.empty() || taken(name)) name = "_GENERIC_" + std::to_string(generics++);
  return name;
}

}  // namespace

StatusOr<MeshDocument> read_drc(std::string_view bytes, const ReadLimits& limits) {
  MD_ASSIGN_OR_RETURN(const std::unique_ptr<draco::Mesh> mesh, decode_draco_mesh(bytes, limits));
  MeshDocument doc;
  doc.format = MeshFormat::kDrc;
  MD_ASSIGN_OR_RETURN(TriMesh part, draco_positions_and_faces(*mesh));
  auto state = std::make_shared<DracoState>();
  int texcoords = 0, colors = 0, generics = 0;
  for (int id = 0; id < mesh->num_attributes(); ++id) {
    const draco::PointAttribute* att = mesh->attribute(id);
    if (att->attribute_type() == draco::GeometryAttribute::POSITION) continue;
    if (att->attribute_type() == draco::GeometryAttribute::NORMAL) {
      state->had_normals = true;
      continue;
    }
    const std::string semantic = semantic_name(*mesh, id, texcoords, colors, generics, state->attributes);
    MD_ASSIGN_OR_RETURN(RawAttribute raw,
                        raw_from_draco(*att, part.vertex_count(), semantic,
                                       gltf_component_type(att->data_type()), att->num_components()));
    state->attributes.push_back(std::move(raw));
  }
  doc.parts.push_back(std::move(part));
  doc.state = std::move(state);
  return doc;
}

StatusOr<std::string> write_drc_document(const MeshDocument& doc, const std::vector<PartOutput>& outputs,
                                         const WriteOptions& options) {
  bool had_normals = false;
  if (const std::vector<RawAttribute>* attributes = single_part_attributes(doc, had_normals))
    return write_drc(doc.parts[0], *attributes, had_normals, outputs[0], options);
  const auto [mesh, output] = concatenate(doc.parts, outputs);
  return write_drc(mesh, {}, false, output, options);
}

StatusOr<std::string> write_drc(const TriMesh& mesh, const std::vector<RawAttribute>& attributes,
                                bool write_normals, const PartOutput& output, const WriteOptions& options) {
  const DracoPartAttributes inputs(mesh, attributes, write_normals, output);
  MD_ASSIGN_OR_RETURN(DracoEncoded enc,
                      encode_draco_primitive(output.positions, mesh.triangles, inputs.list(), options,
                                             /*decoded_layout=*/false));
  return std::move(enc.bytes);
}

}  // namespace md
