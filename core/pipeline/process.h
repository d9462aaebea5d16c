// The whole pipeline on one uploaded or named file: read, validate, weld, denoise, write. The
// CLI and the service's job worker both call it; neither knows the steps.
#pragma once

#include <string>
#include <vector>

#include "denoise/method_registry.h"
#include "io/mesh_io.h"
#include "pipeline/denoise_document.h"

namespace md {

struct ProcessOptions {
  MeshFormat input_format = MeshFormat::kGlb;
  ReadLimits limits;
  MethodRequest method;  // resolved: method_request() or resolve_params()
  WriteOptions write;    // legend_method and legend_crease_angle_deg are set from `method`
};

struct ProcessResult {
  std::string bytes;  // the output file
  DocumentSummary summary;
  std::vector<PartOutput> outputs;  // per part, for a saliency CSV
};

// Reports the stages "reading" and "writing" (1 of 1) around the method's own. The input is
// taken by value and freed once parsed: a scan's file is 100+ MB and the document holds what
// the writer needs.
StatusOr<ProcessResult> process(std::string input, const ProcessOptions& options,
                                const RunControl& control = {});

}  // namespace md
