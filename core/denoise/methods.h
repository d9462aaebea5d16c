// The comparison methods, with the conventions of the normal-tensor denoiser: an options struct
// whose fields all have defaults (from each method's paper), the RunControl progress/cancel
// hooks, and a DenoiseResult. Users reach them by name through the method table
// (method_registry.h), which also adds the §5 saliency of their output.
#pragma once

#include "denoise/run_control.h"
#include "mesh/adjacency.h"
#include "mesh/tri_mesh.h"

namespace md {

// Uniform Laplacian smoothing, Eq. 2 (ALGORITHM.md §6).
struct LaplacianOptions {
  double lambda = 0.5;  // step towards the neighbours' mean, (0, 1]
  int iterations = 40;  // smoothing steps
};

// Taubin's lambda|mu smoothing (SIGGRAPH 1995): alternating shrink and inflate steps. The
// values are the paper's example (pass-band k_PB = 1/lambda + 1/mu = 0.1).
struct TaubinOptions {
  double lambda = 0.6307;  // positive (shrinking) step
  double mu = -0.6732;     // negative (inflating) step, |mu| > lambda
  int iterations = 20;     // lambda|mu pairs
};

// Anisotropic mean curvature flow, Eq. 5 (Hildebrandt & Polthier 2004; ALGORITHM.md §6).
struct AmcfOptions {
  double crease_angle_deg = 10.0;  // phi: edges bent more than this are damped, lambda_e = 2|e| sin(phi/2)
  double step = 0.05;              // k = step x (mean edge length)^2
  int iterations = 40;
};

// Face-normal-field vertex update, Eq. 6, from normals pre-filtered once (ALGORITHM.md §6).
struct FnfOptions {
  int normal_passes = 10;  // bilateral face-normal filtering passes before the update
  double sigma_s = 0.35;   // range sigma on |n_f - n_g|
  double step = 0.5;       // k of Eq. 6
  int iterations = 20;     // vertex updates with the filtered normals held fixed
};

// Bilateral normal filtering, Zheng et al., IEEE TVCG 17(10) 2011, local iterative scheme:
// face normals filtered with spatial and range Gaussians, then the vertex update of Sun et al.
// 2007. Defaults of the authors' implementation.
struct BilateralNormalOptions {
  double sigma_c_multiple = 1.0;  // spatial sigma = this x mean distance of adjacent face centroids
  double sigma_s = 0.35;          // range sigma on |n_i - n_j|
  int normal_iterations = 20;
  int vertex_iterations = 10;
};

// Guided mesh normal filtering, Zhang et al., Pacific Graphics 2015: a guidance normal per face
// from its most consistent 1-ring patch, joint bilateral filtering over a radius, then the
// vertex update. Defaults of the authors' implementation.
struct GuidedNormalOptions {
  double radius_multiple = 2.0;   // neighbourhood radius = this x mean adjacent centroid distance
  double sigma_c_multiple = 1.0;  // spatial sigma, same unit
  double sigma_s = 0.35;          // range sigma on the guidance normals
  int normal_iterations = 20;
  int vertex_iterations = 10;
};

// The individual methods. They leave DenoiseResult::saliency empty (md::denoise computes it).
StatusOr<DenoiseResult> denoise_laplacian(const TriMesh& mesh, const LaplacianOptions& o,
                                          const RunControl& c);
StatusOr<DenoiseResult> denoise_taubin(const TriMesh& mesh, const TaubinOptions& o, const RunControl& c);
// Taubin's smoothing of a mesh's `positions` in place, over its adjacency: for a method that
// measures a smoothed copy of its input. kCancelled when `c` asks; it reports no progress (a part
// of the caller's stage).
Status taubin_smooth(std::vector<Vec3>& positions, const Adjacency& adj, const TaubinOptions& o,
                     const RunControl& c);
StatusOr<DenoiseResult> denoise_amcf(const TriMesh& mesh, const AmcfOptions& o, const RunControl& c);
StatusOr<DenoiseResult> denoise_fnf(const TriMesh& mesh, const FnfOptions& o, const RunControl& c);
StatusOr<DenoiseResult> denoise_bilateral_normal(const TriMesh& mesh, const BilateralNormalOptions& o,
                                                 const RunControl& c);
StatusOr<DenoiseResult> denoise_guided_normal(const TriMesh& mesh, const GuidedNormalOptions& o,
                                              const RunControl& c);

}  // namespace md
