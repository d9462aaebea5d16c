// The normal-tensor denoiser of Tsuchie & Higashi, "Surface mesh denoising with normal tensor
// framework", Graphical Models 74 (2012) 130-139, as specified by ALGORITHM.md §1-§5 and §7.
#pragma once

#include "denoise/ntf_options.h"
#include "denoise/run_control.h"
#include "mesh/tri_mesh.h"

namespace md {

// Denoises `mesh` (validated: validate_mesh) and returns the moved positions with the same
// triangles, the §5 saliency of the result and the convergence series. Deterministic: the
// result is bit-identical for every thread count. Fails with kCancelled when control.cancel is
// raised (checked once per iteration) and with kUnprocessable for options out of range.
StatusOr<DenoiseResult> denoise_ntf(const TriMesh& mesh, const NtfOptions& options = {},
                                    const RunControl& control = {});

// The straightforward version of the same (the full iterative eigen-decomposition of every
// tensor in every iteration), kept to test the optimised one against: their outputs agree to
// within 1e-9 of the bounding-box diagonal.
StatusOr<DenoiseResult> denoise_ntf_reference(const TriMesh& mesh, const NtfOptions& options = {},
                                              const RunControl& control = {});

}  // namespace md
