// Reading and writing meshes in every supported format. A MeshDocument holds the denoisable
// triangle sets ("parts": each glTF triangle primitive, or the one mesh of a .drc/.off/.ply/.obj)
// plus what the writer needs to give the rest of the file back unchanged.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "io/formats.h"
#include "io/read_limits.h"
#include "mesh/tri_mesh.h"
#include "mesh/vertex_saliency.h"
#include "util/status.h"

namespace md {

// Format-specific state kept for the writer (the glTF scene, the Draco attributes).
struct RawAttribute;
struct DocumentState {
  virtual ~DocumentState() = default;
  // Part `part`'s own attributes besides POSITION and NORMAL, and whether it had normals: what
  // a writer of another format carries over.
  virtual const std::vector<RawAttribute>& attributes_of(std::size_t part, bool& had_normals) const = 0;
};

struct MeshDocument {
  MeshFormat format = MeshFormat::kOff;        // the format it was read from
  std::vector<TriMesh> parts;                  // local space, the file's own vertex layout
  std::shared_ptr<const DocumentState> state;  // null for OFF/PLY/OBJ
  std::size_t skipped_primitives = 0;          // glTF POINTS/LINES primitives passed through
};

// Per part, what the writer stores: new positions and the saliency of §5, in the part's layout.
struct PartOutput {
  std::vector<Vec3> positions;
  VertexSaliency saliency;
};

// `positions` with no saliency (zero triples and directions, class kNone): for a file that is
// written without being denoised (generated or converted meshes).
PartOutput unscored_output(std::vector<Vec3> positions);

struct WriteOptions {
  MeshFormat format = MeshFormat::kGlb;
  bool draco = false;               // glTF output: compress with KHR_draco_mesh_compression
  int draco_position_bits = 14;     // quantisation of positions in Draco output (0 = lossless float)
  int draco_compression_level = 7;  // 0 (fastest) .. 10 (smallest)
  std::string legend_method;        // the method that made the saliency, in mesh.extras; none if empty
  double legend_crease_angle_deg = 10.0;
};

// Reads `bytes` as `format`. Never reads anything but `bytes` (no external URIs, no files).
StatusOr<MeshDocument> read_mesh(std::string_view bytes, MeshFormat format, const ReadLimits& limits = {});

// The saliency a meshdenoise output carries for part `part` (_SALIENCY and _FEATURE_CLASS, as
// the writers store them; directions are not read); none when the file has neither or they do
// not fit the part (a file from elsewhere, OFF/PLY/OBJ).
std::optional<VertexSaliency> read_saliency(const MeshDocument& doc, std::size_t part);

// Writes `doc` with its parts replaced by `outputs` (one per part, same vertex counts).
StatusOr<std::string> write_mesh(const MeshDocument& doc, const std::vector<PartOutput>& outputs,
                                 const WriteOptions& options);

}  // namespace md
