#include "pipeline/process.h"

namespace md {

StatusOr<ProcessResult> process(std::string input, const ProcessOptions& options, const RunControl& control) {
  if (options.method.method == nullptr) return Status(StatusCode::kInternal, "process() needs a method");
  control.report("reading", 0, 1);
  MD_ASSIGN_OR_RETURN(MeshDocument doc, read_mesh(input, options.input_format, options.limits));
  std::string().swap(input);
  MD_ASSIGN_OR_RETURN(DocumentResult denoised, denoise_document(doc, options.method, control));
  if (control.cancelled()) return Cancelled();
  control.report("writing", 0, 1);
  WriteOptions write = options.write;
  write.legend_method = options.method.method->name;
  write.legend_crease_angle_deg = options.method.values.at("crease_angle");
  ProcessResult result;
  MD_ASSIGN_OR_RETURN(result.bytes, write_mesh(doc, denoised.outputs, write));
  result.summary = std::move(denoised.summary);
  result.outputs = std::move(denoised.outputs);
  return result;
}

}  // namespace md
