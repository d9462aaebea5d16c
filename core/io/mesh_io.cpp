// Reading and writing through the format table, and what the format writers share.
#include "io/mesh_io.h"

#include <limits>

#include "io/format_support.h"

namespace md {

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
  if (doc.state == nullptr) return nullptr;
  return &doc.state->attributes_of(0, had_normals);
}

StatusOr<MeshDocument> plain_document(StatusOr<TriMesh> mesh, MeshFormat format) {
  if (!mesh.ok()) return mesh.status();
  MeshDocument doc;
  doc.format = format;
  doc.parts.push_back(std::move(mesh).value());
  return doc;
}

StatusOr<MeshDocument> read_mesh(std::string_view bytes, MeshFormat format, const ReadLimits& limits) {
  return format.spec().read(bytes, limits);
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
  return options.format.spec().write(doc, outputs, options);
}

}  // namespace md
