// What every reader fuzz target does with its input: read it as one format with small limits,
// and when that succeeds, validate, denoise (two iterations) and write it back, so the core and
// the writers see every mesh a reader can produce. Any crash, sanitizer report or broken
// invariant (write_mesh failing on what read_mesh accepted, but for a clear refusal) aborts the run.
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string_view>

#include "io/mesh_io.h"
#include "pipeline/denoise_document.h"

namespace md::fuzz {

// A writer may refuse what a format cannot store (kUnprocessable, with a message: e.g. integer
// attributes too wide for Draco); anything else is a bug.
inline void expect_ok(const Status& status, const char* what) {
  if (status.ok() || (status.code() == StatusCode::kUnprocessable && !status.message().empty())) return;
  std::fprintf(stderr, "writing %s failed: %s\n", what, status.message().c_str());
  std::abort();
}

inline void exercise(const uint8_t* data, size_t size, MeshFormat format) {
  ReadLimits limits;
  limits.max_vertices = 20000;  // small, so each execution stays fast
  limits.max_triangles = 40000;
  limits.max_json_bytes = 1u << 20;
  auto doc = read_mesh(std::string_view(reinterpret_cast<const char*>(data), size), format, limits);
  if (!doc.ok()) {
    if (doc.status().message().empty()) std::abort();  // every refusal says why
    return;
  }
  for (const TriMesh& part : doc.value().parts)
    if (!validate_mesh(part).ok()) return;  // the service refuses these before denoising
  RunControl control;
  control.threads = 1;
  auto result = denoise_document(doc.value(), method_request("ntf", {{"iterations", 2}}).value(), control);
  if (!result.ok()) return;  // e.g. no triangles at all
  // The outputs the service offers for any input: its own format, glb, drc, Draco-in-glb.
  for (MeshFormat out : {format, MeshFormat::kGlb, MeshFormat::kDrc}) {
    WriteOptions write;
    write.format = out;
    expect_ok(write_mesh(doc.value(), result.value().outputs, write).status(), format_name(out));
  }
  WriteOptions draco_glb;
  draco_glb.draco = true;
  expect_ok(write_mesh(doc.value(), result.value().outputs, draco_glb).status(), "glb+draco");
}

}  // namespace md::fuzz
