// The whole job on one file: every part is validated, welded by position, denoised, and its
// positions and saliency scattered back to the file's own vertex layout (no cracks: copies of
// one welded vertex get the same position).
#pragma once

#include <string>
#include <vector>

#include "denoise/method_registry.h"
#include "denoise/run_control.h"
#include "io/mesh_io.h"

namespace md {

struct DocumentSummary {
  std::size_t parts = 0;
  std::size_t vertices = 0;         // as in the file
  std::size_t welded_vertices = 0;  // after welding by position
  std::size_t faces = 0;
  std::size_t surface = 0, crease = 0, corner = 0, unclassified = 0;  // welded vertices by class
  MeshReport report;  // degenerate faces, boundary/non-manifold edges, isolated vertices (summed)
  int iterations = 0;
  double mean_displacement = 0.0;   // mean |V_out - V_in| over the file's vertices
  std::vector<StageTime> stages;    // the method's stages and "saliency", summed over parts
  double seconds = 0;               // denoising, summed over parts
  std::vector<double> convergence;  // c_n of the largest part
};

struct DocumentResult {
  std::vector<PartOutput> outputs;  // one per part
  DocumentSummary summary;
};

// Fails with kUnprocessable when the file has no triangle to denoise.
StatusOr<DocumentResult> denoise_document(const MeshDocument& doc, const MethodRequest& method,
                                          const RunControl& control);

// ALGORITHM.md §5 CSV: vertex,s_surface,s_crease,s_corner,class,class_name,dir_x,dir_y,dir_z
// (vertices numbered across parts in order).
std::string saliency_csv(const std::vector<PartOutput>& outputs);

}  // namespace md
