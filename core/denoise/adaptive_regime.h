// Internal to the adaptive method (adaptive.cpp): what it measures on its input before it
// filters, the noise and the kind of shape, from which its stop and its range sigma follow.
#pragma once

#include <cstddef>
#include <vector>

#include "denoise/face_ops.h"
#include "denoise/run_control.h"
#include "mesh/adjacency.h"
#include "mesh/tri_mesh.h"

namespace md {
namespace adaptive {

// Median of `values` (reordered).
double median_of(std::vector<double>& values);

// Per vertex, the sum of area x unit normal over its faces: three times the gradient of the
// enclosed volume at the vertex, and, normalised, its area-weighted normal.
void area_normal_sums(const TriMesh& mesh, const Adjacency& adj, const FaceGeometry& g, int threads,
                      std::vector<Vec3>& out);

// Area-weighted unit vertex normals (0 where the faces cancel or are degenerate).
void vertex_normals(const TriMesh& mesh, const Adjacency& adj, const FaceGeometry& g, int threads,
                    std::vector<Vec3>& out);

// The two noise estimates of estimate_normal_noise (adaptive.h): from r = L x along the normal
// (inflated by curvature) and from L r (inflated near creases).
struct NoiseEstimates {
  double first = 0, second = 0;  // in length units
  std::size_t samples = 0;       // vertices with a usable ring
};
NoiseEstimates first_and_second_difference_noise(const TriMesh& mesh, const Adjacency& adj,
                                                 const FaceGeometry& g, int threads);

// The noise estimate of estimate_normal_noise from its two parts.
double noise_of(const NoiseEstimates& e, bool use_second_difference);

// The share (0, 1] of the discrepancy target that the stop keeps: below 1 on a coarse curved
// mesh whose roughness at the ring's scale is partly shape. `unit`: the face spacing.
double shape_share_of_target(const NoiseEstimates& e, double unit);

// How far (0 to 1) the mesh is a coarse curved one without creases, how far a finer smooth one
// flat nowhere, how far its rounds are Taubin's low-pass (the coarse share, falling off sooner
// with creases), and how far it has sharp bends, edges that two Taubin pairs leave bent by over
// 30 degrees (what the white share of the stop keeps, adaptive_stop.h); 0 when `control` cancels.
// With `crease_lines`, sharp bends that run in lines (a CAD mesh's rims) keep a mesh from reading
// as coarse curved.
struct CurvedShares {
  double coarse = 0, smooth = 0, lowpass = 0, sharp = 0;
  double uncreased = 0;  // how far it is free of creases (the coarse share's crease measures)
};
CurvedShares curved_shares(const TriMesh& input, const Adjacency& adj, const RunControl& control,
                           bool crease_lines = true);

// The share where the range sigma widens from sigma_s to curved_sigma_s: the coarse one, or
// (with `smooth_shapes`) the larger of the two.
inline double widening_share(const CurvedShares& shares, bool smooth_shapes) {
  return smooth_shapes && shares.smooth > shares.coarse ? shares.smooth : shares.coarse;
}
double curved_share(const TriMesh& input, const Adjacency& adj, bool smooth_shapes,
                    const RunControl& control);  // widening_share of curved_shares

}  // namespace adaptive
}  // namespace md
