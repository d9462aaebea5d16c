#include "pipeline/denoise_document.h"

#include <charconv>

#include "io/simple_formats.h"
#include "mesh/weld.h"
#include "pipeline/spatial_order.h"

namespace md {

namespace {

void add_report(MeshReport& total, const MeshReport& r) {
  total.vertices += r.vertices;
  total.faces += r.faces;
  total.degenerate_faces += r.degenerate_faces;
  total.boundary_edges += r.boundary_edges;
  total.nonmanifold_edges += r.nonmanifold_edges;
  total.isolated_vertices += r.isolated_vertices;
}

void count_classes(const std::vector<FeatureClass>& classes, DocumentSummary& s) {
  for (FeatureClass c : classes) {
    if (c == FeatureClass::kSurface)
      ++s.surface;
    else if (c == FeatureClass::kCrease)
      ++s.crease;
    else if (c == FeatureClass::kCorner)
      ++s.corner;
    else
      ++s.unclassified;
  }
}

}  // namespace

StatusOr<DocumentResult> denoise_document(const MeshDocument& doc, const MethodRequest& method,
                                          const RunControl& control) {
  if (doc.parts.empty()) return Unprocessable("the file has no triangle mesh to denoise");
  DocumentResult result;
  DocumentSummary& summary = result.summary;
  summary.parts = doc.parts.size();
  double displacement_sum = 0.0;
  std::size_t largest = 0;
  const int parts = static_cast<int>(doc.parts.size());
  for (int p = 0; p < parts; ++p) {
    const TriMesh& part = doc.parts[p];
    MeshReport report;
    Status valid = validate_mesh(part, &report);
    if (!valid.ok())
      return parts == 1 ? valid : Status(valid.code(), "part " + std::to_string(p) + ": " + valid.message());
    add_report(summary.report, report);
    WeldedMesh welded = weld_by_position(part);
    sort_spatially(welded);  // the file's vertex order need not be one the caches like
    // Progress over all parts: part p's iteration k is overall step p*N + k of parts*N.
    RunControl part_control = control;
    part_control.on_progress = [&, p](const Progress& pr) {
      if (!control.on_progress) return;
      control.on_progress(Progress{pr.stage, p * pr.total + pr.iteration, parts * pr.total});
    };
    MD_ASSIGN_OR_RETURN(DenoiseResult denoised, denoise(welded.mesh, method, part_control));
    PartOutput out;
    out.positions = scatter_to_original(denoised.mesh.positions, welded.to_welded);
    out.saliency.saliency = scatter_to_original(denoised.saliency.saliency, welded.to_welded);
    out.saliency.classes = scatter_to_original(denoised.saliency.classes, welded.to_welded);
    out.saliency.directions = scatter_to_original(denoised.saliency.directions, welded.to_welded);
    for (std::size_t i = 0; i < part.vertex_count(); ++i)
      displacement_sum += (out.positions[i] - part.positions[i]).norm();
    summary.vertices += part.vertex_count();
    summary.welded_vertices += welded.mesh.vertex_count();
    summary.faces += part.face_count();
    count_classes(denoised.saliency.classes, summary);
    summary.iterations = std::max(summary.iterations, denoised.iterations_run);
    for (const StageTime& stage : denoised.stages) add_stage_time(summary.stages, stage.name, stage.seconds);
    summary.seconds += denoised.seconds;
    if (part.face_count() >= largest) {
      largest = part.face_count();
      summary.convergence = denoised.convergence;
    }
    result.outputs.push_back(std::move(out));
  }
  summary.mean_displacement =
      summary.vertices ? displacement_sum / static_cast<double>(summary.vertices) : 0.0;
  return result;
}

std::string saliency_csv(const std::vector<PartOutput>& outputs) {
  static const char* kNames[] = {"surface", "crease", "corner"};
  std::string csv = "vertex,s_surface,s_crease,s_corner,class,class_name,dir_x,dir_y,dir_z\n";
  std::size_t vertex = 0;
  for (const PartOutput& out : outputs) {
    const VertexSaliency& s = out.saliency;
    for (std::size_t i = 0; i < s.classes.size(); ++i, ++vertex) {
      const int cls = s.classes[i] == FeatureClass::kNone ? -1 : static_cast<int>(s.classes[i]);
      csv += std::to_string(vertex);
      for (int k = 0; k < 3; ++k) {
        csv += ',';
        append_double(csv, s.saliency[i][k]);
      }
      csv += ',' + std::to_string(cls) + ',' + (cls < 0 ? "none" : kNames[cls]);
      for (int k = 0; k < 3; ++k) {
        csv += ',';
        append_double(csv, s.directions[i][k]);
      }
      csv += '\n';
    }
  }
  return csv;
}

}  // namespace md
