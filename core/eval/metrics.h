// Quality figures of a denoised mesh against its clean ground truth (METRICS.md). Both meshes
// must have the same connectivity: denoising moves vertices, it does not change triangles.
#pragma once

#include "mesh/tri_mesh.h"

namespace md {

// Ea: mean angle in degrees between the unit face normals of `result` and `truth`.
double mean_normal_error_deg(const TriMesh& result, const TriMesh& truth);

// Signed volume change of `result` against `truth`, in percent.
double volume_change_pct(const TriMesh& result, const TriMesh& truth);

}  // namespace md
