// Format dispatch and conversions between formats.
#include "io/mesh_io.h"

#include <limits>

#include "io/draco_codec.h"
#include "io/gltf_model.h"
#include "io/simple_formats.h"

namespace md {

namespace {

// All parts as one mesh (indices offset), for formats that hold a single mesh.
std::pair<TriMesh, PartOutput> concatenate(const std::vector<TriMesh>& parts,
                                           const std::vector<PartOutput>& outputs) {
  TriMesh mesh;
  PartOutput out;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const uint32_t base = static_cast<uint32_t>(mesh.positions.size());
    mesh.positions.insert(mesh.positions.end(), outputs[i].positions.begin(), outputs[i].positions.end());
    for (const Triangle& t : parts[i].triangles)
      mesh.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
    const VertexSaliency& s = outputs[i].saliency;
    out.saliency.saliency.insert(out.saliency.saliency.end(), s.saliency.begin(), s.saliency.end());
    out.saliency.classes.insert(out.saliency.classes.end(), s.classes.begin(), s.classes.end());
    out.saliency.directions.insert(out.saliency.directions.end(), s.directions.begin(), s.directions.end());
  }
  out.positions = mesh.positions;
  return {std::move(mesh), std::move(out)};
}

// The raw attributes of a single-part document, whatever format it came from.
const std::vector<RawAttribute>* single_part_attributes(const MeshDocument& doc, bool& had_normals) {
  had_normals = false;
  if (doc.parts.size() != 1) return nullptr;
  if (const auto* g = dynamic_cast<const GltfState*>(doc.state.get())) {
    had_normals = g->refs[0].had_normals;
    return &g->refs[0].attributes;
  }
  if (const auto* d = dynamic_cast<const DracoState*>(doc.state.get())) {
    had_normals = d->had_normals;
    return &d->attributes;
  }
  return nullptr;
}

}  // namespace

StatusOr<MeshDocument> read_mesh(std::string_view bytes, MeshFormat format, const ReadLimits& limits) {
  switch (format) {
    case MeshFormat::kGlb:
      return read_gltf(bytes, true, limits);
    case MeshFormat::kGltf:
      return read_gltf(bytes, false, limits);
    case MeshFormat::kDrc:
      return read_drc(bytes, limits);
    default:
      break;
  }
  StatusOr<TriMesh> mesh = format == MeshFormat::kOff   ? read_off(bytes, limits)
                           : format == MeshFormat::kPly ? read_ply(bytes, limits)
                                                        : read_obj(bytes, limits);
  if (!mesh.ok()) return mesh.status();
  MeshDocument doc;
  doc.format = format;
  doc.parts.push_back(std::move(mesh).value());
  return doc;
}

PartOutput unscored_output(std::vector<Vec3> positions) {
  PartOutput out;
  out.saliency.saliency.assign(positions.size(), Vec3::Zero());
  out.saliency.classes.assign(positions.size(), FeatureClass::kNone);
  out.saliency.directions.assign(positions.size(), Vec3::Zero());
  out.positions = std::move(positions);
  return out;
}

StatusOr<std::string> write_mesh(const MeshDocument& doc, const std::vector<PartOutput>& outputs,
                                 const WriteOptions& options) {
  if (outputs.size() != doc.parts.size())
    return Status(StatusCode::kInternal, "one output per part is required");
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    if (outputs[i].positions.size() != doc.parts[i].vertex_count() ||
        outputs[i].saliency.classes.size() != doc.parts[i].vertex_count())
      return Status(StatusCode::kInternal, "an output does not match its part's vertex count");
    for (const Vec3& p : outputs[i].positions)  // glTF and Draco store 32-bit floats
      if (!p.allFinite() || p.cwiseAbs().maxCoeff() > std::numeric_limits<float>::max())
        return Unprocessable("a denoised coordinate is beyond the 32-bit float range; scale the mesh down");
  }
  bool had_normals = false;
  const std::vector<RawAttribute>* attributes = single_part_attributes(doc, had_normals);
  switch (options.format) {
    case MeshFormat::kGlb:
    case MeshFormat::kGltf: {
      if (const auto* g = dynamic_cast<const GltfState*>(doc.state.get()))
        return write_gltf(*g, doc.parts, outputs, options);
      const GltfState state =
          make_single_mesh_state(attributes ? *attributes : std::vector<RawAttribute>{}, had_normals);
      return write_gltf(state, doc.parts, outputs, options);
    }
    case MeshFormat::kDrc: {
      if (attributes != nullptr)
        return write_drc(doc.parts[0], *attributes, had_normals, outputs[0], options);
      const auto [mesh, output] = concatenate(doc.parts, outputs);
      return write_drc(mesh, {}, false, output, options);
    }
    default:
      break;
  }
  const TriMesh mesh = concatenate(doc.parts, outputs).first;
  if (options.format == MeshFormat::kOff) return write_off(mesh);
  if (options.format == MeshFormat::kPly) return write_ply(mesh);
  return write_obj(mesh);
}

}  // namespace md
