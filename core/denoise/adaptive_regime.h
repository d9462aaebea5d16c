// Internal to the adaptive method (adaptive.cpp): what it measures on its input before it
// filters, the noise and the kind of shape, from which its stop and its range sigma follow.
#pragma once

#include <cstddef>
#include <vector>

#include "denoise/adaptive.h"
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

// The noise estimates of estimate_normal_noise (adaptive.h): from r = L x along the normal
// (inflated by curvature), from L r (inflated near creases), and from the normal differences of
// edge-adjacent faces (inflated by curvature, held by creases while they are fewer than half the
// edges).
struct FacePairNoise {
  double sigma = 0;  // in length units
  double turn = 0;   // radians: what that sigma turns the median pair's normals by, to first order
};
struct NoiseEstimates {
  double first = 0, second = 0;  // in length units
  FacePairNoise pairs;
  std::size_t samples = 0;  // vertices with a usable ring
};
NoiseEstimates noise_estimates(const TriMesh& mesh, const Adjacency& adj, const FaceGeometry& g, int threads);

// The noise estimate of estimate_normal_noise from its parts: the lower vertex estimate, at most
// kFacePairCap x the face pairs' where their first-order gain holds. A star prism's sides one
// face wide read 6.6x its noise by the vertex estimates at 0.1, its sides two faces wide 3.5x;
// the face pairs 1.65x and 1.36x (their creases, a third and a sixth of the edges, shift the
// median), a turn of 0.30 and 0.24 rad, and the estimate 2.5x and 2.0x. On the corpus and the
// other cases of bench/robustness the vertex estimates read at most 1.36x the pairs', but on the
// 7.6:1 cylinder 2.1x and 1.6x at 0.1 and 0.2, where a turn of 0.54 and 0.90 rad saturates its
// normals and the pairs read low (0.44-0.62x the noise on a cylinder of such triangles). The cap
// stands fully up to a turn of kLinearTurn and is gone at kNonlinearTurn. A cap of 2 left a star
// with sides of one face above its input's crease error, 1.25 above its Hd_sym on a draw.
constexpr double kFacePairCap = 1.5;
constexpr double kLinearTurn = 0.35, kNonlinearTurn = 0.5;
double noise_of(const NoiseEstimates& e, NoiseParts parts);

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
