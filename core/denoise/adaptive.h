// The `adaptive` method: bilateral face-normal filtering alternating with vertex updates
// (Sun et al. 2007), with every scale taken from the mesh itself:
//  - the spatial sigma is the mean distance between centroids of edge-adjacent faces;
//  - two faces whose normals differ by more than noise of the estimated size explains (and by
//    more than 2.5 range sigmas) are on two sides of a feature: they get no weight from each
//    other, where the Gaussian alone gives 1-2 % per pass across a 60-110 degree crease, which
//    over the 50-60 rounds of a run rounds it (a 60 degree fold came out at about 50);
//  - a face on a plane (its ring agrees with it within the noise) takes no neighbour beyond the
//    noise alone, whatever the bend: a crease that the edges cross at a slant is a band of
//    triangles bent below the 2.5 sigmas, which the planes would average in (off on the
//    curved meshes below, whose faces bend from each other by more than the noise);
//  - on a curved mesh without creases (coarse, bent by 10-20 degrees between most faces; or
//    finer but flat nowhere, as two Taubin-smoothed copies of the input show) the range sigma
//    widens, and the cutoff with it: the narrow ones would take the shape's own bends for
//    features and sharpen them into facets;
//  - on a coarse curved mesh (not on the finer smooth shapes) the rounds are Taubin's lambda|mu
//    pairs instead, by its share blended with the filter's round: the filter averages normals that
//    the shape bends 10-30 degrees apart, and the update bends the surface to them, a little more
//    flat each round, where Taubin's pass band keeps the bends and takes the noise;
//  - the noise along the normal is estimated robustly (estimate_normal_noise);
//  - impulse spikes (vertices far off the surface their surroundings continue, a robust quadric
//    through the 2-ring or the 1-ring's plane, measured in that noise, and again in the noise
//    without the spikes found) are projected back first, since the bilateral filter would keep
//    them;
//  - boundary vertices move like interior ones, to the planes of their own faces, except where
//    those faces meet at a feature (nothing would hold the vertex along it); ntf, after
//    ALGORITHM.md section 7, holds every boundary vertex, which leaves an open scan's border as
//    noisy as it came;
//  - the iterations stop by the discrepancy principle: once the vertices have moved (RMS) by
//    `discrepancy` x the noise, landing exactly on that amount; less on a coarse curved mesh,
//    where the first-difference estimate exceeds the second by more than their spread and that
//    excess, the shape's part, bends the surface a lot between faces (the movement would take
//    that shape away; on a fine smooth mesh the same excess is a smooth bend and the whole
//    target stays); less again on a mesh with sharp bends where the first round's removal along
//    the normals agrees with its neighbours' (noise taken away leaves a removal that
//    anticorrelates with its ring's; shape taken away, a bend rounded or a tip sunk, one that
//    correlates); where the rounds diverge (their steps grow for five rounds in a row, as on
//    long thin triangles under noise of about their short side), at the smallest step; and where
//    they drift (the movement grows at a steady rate after the noise is gone, as the filter
//    facets narrow curved strips), there;
//  - faces that the noise folded over (a normal turned by more than 90 degrees from the side
//    its neighbours agree on) are unfolded after the rounds by moving their vertices along the
//    surface (within the tangent plane, along a crease, not at a corner), which neither the
//    filter nor the update does: at noise of half the edge length, 4-6 % of the corpus torus's
//    and bunny's faces came out folded without it;
//  - what the filter removed and the noise cannot explain is given back: the removed offsets
//    along the normals, averaged over the 1-ring, beyond 2.25 x what averaged noise would leave
//    (the filter's shrinkage of detail and features is smooth, noise is not); and a vertex that
//    moved with its ring by more than 2.5 x the noise, not as an outlier taken back to its ring,
//    is moved back to that distance (a small feature the rounds absorbed into a corner, or a tip),
//    and so is one that moved alone by more than 4 x, further than the noise puts a vertex;
//    by the filter's share of the rounds (after Taubin's pairs it gave noise back: the corpus
//    torus at 0.1, Ea 1.06 -> 1.45 deg);
//  - on a closed mesh the enclosed volume of the input is restored by one common offset along
//    the vertex normals.
// The measurements behind each part (bench/quality --ablation) are in README "The adaptive method".
#pragma once

#include "denoise/run_control.h"
#include "mesh/adjacency.h"
#include "mesh/tri_mesh.h"
#include "util/status.h"

namespace md {

// The numbers are multiples of quantities measured on the mesh, so none depends on its size or
// units. The use_* switches exist for the ablation (bench/quality --ablation); all on is the method.
struct AdaptiveOptions {
  int max_outer_iterations =
      60;                 // upper bound on filter+update rounds; the stopping rule ends most runs earlier
  int normal_passes = 2;  // bilateral face-normal passes per round
  int vertex_passes = 8;  // vertex updates per round, towards the filtered normals
  double sigma_s = 0.35;  // range sigma on |n_f - n_g| (Zheng et al.'s value)
  double curved_sigma_s = 1.0;  // the range sigma on a curved mesh without creases (swept in README)
  double discrepancy = 1.3;     // stop at an RMS movement of this x the estimated noise (Morozov's tau > 1:
                                // the movement also holds the filter's own error; swept in README)
  // Faces whose normals differ by more than the larger of these lie on two sides of a feature and
  // get no weight from each other: range_cutoff x the range sigma (sigma_s, wider on a curved
  // mesh), and noise_cutoff x the estimated noise over the face spacing, which noise alone
  // rarely exceeds (adjacent faces' normals differ by about 0.9 x that ratio at the median, 2.9 x
  // at the 90th percentile, on the corpus's flat shapes at sigma 0.1), so that noise is never
  // taken for a feature.
  double range_cutoff = 2.5;
  double noise_cutoff = 3.75;
  bool use_discrepancy_stop = true;  // false: always run max_outer_iterations
  bool use_divergence_stop = true;   // false: run on while the rounds' steps grow (with the stop on)
  bool use_drift_stop = true;    // false: run on while the movement grows at a steady rate (with the stop on)
  bool use_shape_share = true;   // false: the same discrepancy target on coarse curved meshes
  bool use_curved_range = true;  // false: sigma_s on every mesh
  bool use_smooth_shapes = true;   // false: only coarse curved meshes widen the range sigma
  bool use_widened_cutoff = true;  // false: cut at range_cutoff x sigma_s where the sigma widens
  bool use_white_share = true;     // false: the same target whatever the first round took
  bool use_curved_lowpass = true;  // false: the bilateral filter's rounds on coarse curved meshes too
  bool use_crease_lines = true;    // false: rims and other crease lines leave a mesh coarse curved
  bool use_second_difference_noise =
      true;                          // false: noise from the first difference only (curvature inflates it)
  bool use_face_pair_noise = true;   // false: the vertex estimates alone (creases inflate them)
  bool use_spike_removal = true;     // false: no impulse pre-pass
  bool use_residual_restore = true;  // false: keep all the filter removed
  bool use_absorbed_feature_restore = true;  // false: the residual pass gives back the averaged removal only
  bool use_lone_move_return = true;   // false: a vertex that moved alone, beyond the noise, keeps its move
  bool use_range_cutoff = true;       // false: every pair weighted by the Gaussians alone
  bool use_plane_cut = true;          // false: faces on a plane cut at the range cutoff too
  bool use_fold_sides = true;         // false: a face beside a fold is not on a plane (plane cut on)
  bool use_moving_boundary = true;    // false: every boundary vertex held fixed, as ntf holds it
  bool use_fold_repair = true;        // false: folded faces stay folded
  bool use_volume_correction = true;  // false: no final volume restoration
};

// Robust estimate of the noise along the normal, in length units. Two estimates, each the
// median absolute deviation (scaled to a Gaussian's sigma) of a per-vertex statistic divided by
// the exact gain that statistic has on i.i.d. noise over the vertex's own rings: the first
// difference r = n.(p - mean of the 1-ring) (inflated by curvature), and its second difference
// r_i - mean_j r_j (which cancels smooth curvature, but is inflated near creases). Each errs only
// upwards, so the lower is returned (the first alone when `second_difference` is false). Where
// most vertices sit on creases both read high; the normal differences of edge-adjacent faces,
// over their gain on i.i.d. noise, do not while creases are fewer than half the edges, and the
// estimate is at most 1.5x theirs where that gain holds (unless `face_pairs` is false).
struct NoiseParts {
  bool second_difference = true, face_pairs = true;
};
double estimate_normal_noise(const TriMesh& mesh, const Adjacency& adj, NoiseParts parts = {});

StatusOr<DenoiseResult> denoise_adaptive(const TriMesh& mesh, const AdaptiveOptions& o,
                                         const RunControl& control);

}  // namespace md
