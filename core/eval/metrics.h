// Quality figures of a denoised mesh against its clean ground truth, as METRICS.md defines
// them. Both meshes must have the same connectivity: denoising moves vertices, it does not
// change triangles.
#pragma once

#include "mesh/tri_mesh.h"

namespace md {

struct QualityFigures {
  double ea_deg = 0;              // mean angle between R's and G's unit face normals
  double ea_max_deg = 0;          // the largest such angle
  double ev = 0;                  // mean distance of R's vertices to G's surface / diag
  double ev_gt2res = 0;           // mean distance of G's vertices to R's surface / diag
  double hd_sym = 0;              // max of both one-sided maxima / diag
  double frac_gt_within = 0;      // fraction of G's vertices within 0.001 x scale of R's surface
  double volume_change_pct = 0;   // (vol R - vol G) / vol G x 100 (closed meshes; else NaN)
  double crease_mae_deg = 0;      // |dihedral R - dihedral G| over G's interior edges above 30 degrees
  double noncrease_mae_deg = 0;   // the same over the other interior edges
  std::size_t flipped_faces = 0;  // faces whose normal turned by more than 90 degrees
};

// Every figure of METRICS.md (uses an AABB tree for the exact point-to-surface distances).
QualityFigures evaluate_quality(const TriMesh& result, const TriMesh& truth);

// Ea alone, and the signed volume change in percent (cheap; used by tests).
double mean_normal_error_deg(const TriMesh& result, const TriMesh& truth);
double volume_change_pct(const TriMesh& result, const TriMesh& truth);

}  // namespace md
