#include "denoise/adaptive.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "denoise/adaptive_folds.h"
#include "denoise/adaptive_regime.h"
#include "denoise/adaptive_spikes.h"
#include "denoise/adaptive_stop.h"
#include "denoise/face_ops.h"
#include "denoise/methods.h"
#include "util/parallel.h"
#include "util/team_governor.h"

namespace md {

namespace {

using adaptive::area_normal_sums;
using adaptive::curved_shares;
using adaptive::CurvedShares;
using adaptive::DivergenceWatch;
using adaptive::DriftWatch;
using adaptive::land_on_target;
using adaptive::mark_fold_sides;
using adaptive::MoveMetric;
using adaptive::noise_estimates;
using adaptive::noise_of;
using adaptive::NoiseEstimates;
using adaptive::remove_spikes;
using adaptive::rms_movement;
using adaptive::shape_share_of_target;
using adaptive::unfold_faces;
using adaptive::vertex_normals;
using adaptive::widening_share;
using Clock = std::chrono::steady_clock;
// An outer iteration that moves the vertices by less than this x the noise on average has
// reached the filter's fixed point: more would change nothing visible.
constexpr double kFixedPoint = 1e-3;
constexpr double kNoiseFloor = 1e-6;

// The range cutoff's floor (2.5 range sigmas, a 52 degree bend) keeps the bends of curved
// surfaces, which exceed the noise on a fine mesh at low noise; but on a plane it lets a
// neighbour across a shallower crease pull the faces towards it. A crease that the mesh's
// edges cross at a slant is a band of triangles bent 30-50 degrees between two planes (the
// bench's cube with a corner cut at 0.1): the planes' faces averaged the band in and rounded
// the crease, and 18 of 20 draws ended worse than their input. So a pair with a face whose ring
// agrees with it within the noise cutoff (kPlaneShare of its neighbours or more: a face on a
// plane) is cut at the noise cutoff alone, and so is one with a face beside a fold below the
// floor, half its ring on either side (adaptive_folds.h). Off on curved meshes (coarse ones and
// smooth ones flat nowhere), whose faces bend from each other by more than the noise
// (adaptive_regime.h).
constexpr double kPlaneShare = 0.75;

double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// Moves the free vertices of a closed mesh by one common distance t along their normals so that
// the enclosed volume returns to `target`: two Newton steps with dV/dt = sum_i |grad_i V|,
// |grad_i V| = |sum_f A_f n_f| / 3.
void restore_volume(TriMesh& mesh, const Adjacency& adj, double target, int threads) {
  FaceGeometry g;
  std::vector<Vec3> sums;
  for (int step = 0; step < 2; ++step) {
    compute_face_geometry(mesh, threads, g);
    area_normal_sums(mesh, adj, g, threads, sums);
    double rate = 0.0;  // serial: the same order for every thread count
    for (std::size_t v = 0; v < mesh.vertex_count(); ++v)
      if (!adj.fixed[v]) rate += sums[v].norm() / 3.0;
    if (!(rate > 0.0)) return;
    const double t = (target - signed_volume(mesh)) / rate;
    parallel_for(mesh.vertex_count(), threads, [&](std::size_t v) {
      const double len = sums[v].norm();
      if (!adj.fixed[v] && len > 0.0) mesh.positions[v] += (t / len) * sums[v];
    });
  }
}

// On a coarse curved mesh without creases the rounds are, by its low-pass share w
// (CurvedShares), Taubin's lambda|mu pairs rather than the bilateral filter and its update. The
// filter averages neighbouring face normals that the shape bends 10-30 degrees apart, and the
// update bends the surface to them: each round flattens the shape a little more (a 32 x 16 torus
// at 0.1, the stop off: Ea 1.88 / 1.67 / 1.83 / 2.36 deg after 1 / 2 / 3 / 5 rounds; taubin's 20
// pairs 0.78), where Taubin's pass band keeps the bends and takes the noise. The discrepancy stop
// stays, its move measured along the input's vertex normals by w (MoveMetric: a pair also moves
// vertices along the surface, which takes no noise away), and so does the shape share of its
// target, which keeps detail such as the bunny's ears. A round with w in (0, 1) is the blend
// before + (1 - w) (filter's move) + w (pair's move), so that no mesh near the boundary is sent
// one way or the other by its noise. The pairs hold every boundary vertex, as taubin does.
Status lowpass_round(const std::vector<Vec3>& before, double w, const Adjacency& adj,
                     const RunControl& control, int team, std::vector<Vec3>& lowpassed,
                     std::vector<Vec3>& positions) {
  lowpassed = before;
  TaubinOptions pair;
  pair.iterations = 1;
  RunControl round_control = control;  // the round's team, as the filter's passes take it
  round_control.threads = team;
  MD_RETURN_IF_ERROR(taubin_smooth(lowpassed, adj, pair, round_control));
  if (w >= 1.0) {
    positions.swap(lowpassed);
    return Status::Ok();
  }
  parallel_for(positions.size(), team, [&](std::size_t v) {
    positions[v] = before[v] + (1.0 - w) * (positions[v] - before[v]) + w * (lowpassed[v] - before[v]);
  });
  return Status::Ok();
}

}  // namespace

double estimate_normal_noise(const TriMesh& mesh, const Adjacency& adj, NoiseParts parts) {
  FaceGeometry g;
  compute_face_geometry(mesh, 1, g);
  return noise_of(noise_estimates(mesh, adj, g, 1), parts);
}

namespace {

// The removed offsets are averaged over the vertex and its 1-ring this many times (Jacobi), and
// given back beyond this many deviations of what i.i.d. noise would leave after that averaging.
// Once, not twice: a second averaging spreads a one-vertex feature, a corner the rounds rounded,
// over two rings, where it no longer stands out of the noise (the corpus chamfer block at 0.1:
// a corner 0.0267 inside the output, Hd_sym 8.89e-3 above its input's 8.66, with two passes at
// 2 deviations; 7.96 with one at 2.25). One pass at 2.0 / 2.25 / 2.5 deviations: dev means Ea
// 2.78 / 2.73 / 2.70 deg, Ev 0.972 / 0.976 / 0.981e-3, and no case of the corpus or the quality
// issue's families worse than its input; two passes at 1.25-1.75 leave the chamfer at 8.49-8.76.
constexpr int kResidualPasses = 1;
constexpr double kResidualSigmas = 2.25;

// One averaging of `values` over each vertex and its 1-ring.
void ring_average(const Adjacency& adj, const std::vector<double>& values, int threads,
                  std::vector<double>& out) {
  out.resize(values.size());
  parallel_for(values.size(), threads, [&](std::size_t v) {
    const uint32_t b = adj.neighbor_offsets[v], e = adj.neighbor_offsets[v + 1];
    double sum = values[v];
    for (uint32_t s = b; s < e; ++s) sum += values[adj.neighbors[s]];
    out[v] = sum / static_cast<double>(e - b + 1);
  });
}

// Per vertex, the norm of its row of the kResidualPasses-fold ring average: the deviation that
// averaging leaves of i.i.d. noise of deviation 1, over the mesh's own rings.
std::vector<double> averaging_gains(const Adjacency& adj, int threads) {
  std::vector<double> gains(adj.neighbor_offsets.size() - 1);
  parallel_for(gains.size(), threads, [&](std::size_t v) {
    thread_local std::vector<std::pair<uint32_t, double>> row, next;
    row.assign(1, {static_cast<uint32_t>(v), 1.0});
    for (int pass = 0; pass < kResidualPasses; ++pass) {
      next.clear();
      for (const auto& [u, weight] : row) {
        const uint32_t b = adj.neighbor_offsets[u], e = adj.neighbor_offsets[u + 1];
        const double share = weight / static_cast<double>(e - b + 1);
        next.emplace_back(u, share);
        for (uint32_t s = b; s < e; ++s) next.emplace_back(adj.neighbors[s], share);
      }
      std::sort(next.begin(), next.end());  // merge the entries of one vertex, in a fixed order
      row.clear();
      for (const auto& [u, weight] : next) {
        if (!row.empty() && row.back().first == u)
          row.back().second += weight;
        else
          row.emplace_back(u, weight);
      }
    }
    double sum_sq = 0.0;
    for (const auto& entry : row) sum_sq += entry.second * entry.second;
    gains[v] = std::sqrt(sum_sq);
  });
  return gains;
}

// The averaging also spreads a single vertex's large removal over its ring. Where the rounds
// absorb a small feature (the bench's cube of 8 per side whose corner cut spans one vertex's
// ring: the facet's centre went 12 deviations out, to the cube's corner, its ring 3-5 towards the
// cube's edges; Hd_sym 61.45e-3 where the input had 17.36) the average gives back too little. A
// vertex that moved by more than kFaithfulSigmas deviations, with its ring, and not towards its
// ring from a place off it (an outlier the noise made) is moved back along its displacement to
// that distance from where it came in. At 2.5: Hd_sym 15.90e-3. Outputs worse than their input
// over noise seeds 100-119, that cube at 0.1 / 0.2 and a cube of 12 with the same cut: 20 / 19 /
// 13 without; 12 / 9 / 4 at 3.0; 8 / 7 / 3 at 2.5; 7 / 6 / 1 at 2.0, where the bench's L block
// and 4:1 box begin to pay for it (README "The adaptive method", step 5).
constexpr double kFaithfulSigmas = 2.5;

// An outlier the noise made ends near its ring once the rounds have taken it back. A vertex that
// still stands off its ring by more than this many deviations (along its move) is a tip of the
// shape that the noise cannot explain, and the rounds' sinking of it is absorption, not outlier
// removal: the bench's sphere with six tight bumps at sigma 0.05, whose tips stand some 25
// deviations over their rings, sank them 5 deviations (crease error 3.44 -> 4.80 deg, Hd_sym
// 3.37 -> 4.35e-3). Counted on the input's offset instead, at 5 deviations, the corpus torus at
// 0.1 lost a vertex its curvature had put off its ring (Hd_sym 2.57 -> 3.48e-3); at 3 on the
// output's offset no case of the corpus changes.
constexpr double kTipSigmas = 3.0;

// A vertex that moved alone, its ring staying, by more than this many deviations: further than
// noise along the normal puts a vertex (beyond 4 deviations once in 16,000), unless it was an
// outlier the noise put off its ring. Such are the vertices beside a crease that crosses the
// mesh's triangles at a slant, which the rounds take up to 8 deviations along the surface onto
// the crease line (the bench's cube of 20 cut at 1.8 at 0.1: outputs worse than their input on 16
// of 20 draws, crease error); they are moved back to that distance: 4 of 20. At 3.5: 0 of 20, but
// the plain cubes' Hd_sym up by half (isotropic noise moves a crease vertex across the crease by
// more); 4.5, 9 of 20 (README "The adaptive method", step 5).
constexpr double kLoneSigmas = 4.0;

// What the return of absorbed features moves back (AdaptiveOptions).
struct ReturnParts {
  bool absorbed_features = true;  // moves shared with the ring, beyond kFaithfulSigmas
  bool lone_moves = true;         // moves the ring did not share, beyond kLoneSigmas
};

// Per vertex, the move back when it moved with a feature of its ring or alone (above), else
// zero. The move is along the whole displacement, not the normal: the rounds take such a vertex
// along the surface as much as across it (with one seed, the corner cut's centre moved 12.6
// deviations, 1.3 of them along its output normal). `to` holds the positions after the rounds.
Vec3 absorbed_feature_return(const std::vector<Vec3>& from, const std::vector<Vec3>& to, const Adjacency& adj,
                             double noise, const ReturnParts& parts, std::size_t v) {
  const uint32_t b = adj.neighbor_offsets[v], e = adj.neighbor_offsets[v + 1];
  const Vec3 removed = from[v] - to[v];
  const double length = removed.norm(), bound = kFaithfulSigmas * noise;
  if (e == b || length <= bound) return Vec3::Zero();
  const Vec3 direction = removed / length;
  double ring = 0.0;  // the ring's mean move along `direction`
  Vec3 centre = Vec3::Zero();
  for (uint32_t s = b; s < e; ++s) {
    const uint32_t j = adj.neighbors[s];
    ring += direction.dot(from[j] - to[j]);
    centre += from[j];
  }
  const double count = static_cast<double>(e - b);
  ring /= count;
  // The ring moved the same way, by more than averaged noise explains; or the vertex alone,
  // further than noise explains.
  double kept = bound;
  if (ring <= kResidualSigmas * noise / std::sqrt(count)) {
    kept = kLoneSigmas * noise;
    if (!parts.lone_moves || length <= kept) return Vec3::Zero();
  } else if (!parts.absorbed_features) {
    return Vec3::Zero();
  }
  // An outlier the noise put off its ring, taken back towards it, is the filter's job; a tip
  // still off its ring after the rounds is not.
  const double offset_in = direction.dot(from[v] - centre / count), offset_out = offset_in - (length - ring);
  if (offset_in > bound && offset_out <= kTipSigmas * noise) return Vec3::Zero();
  return (length - kept) * direction;
}

// Gives back what the filter removed beyond what the noise explains: the removed offsets along
// the output's normals, averaged (noise averages out, the filter's smooth shrinkage of detail
// and features does not), soft-thresholded at kResidualSigmas x the deviation averaged noise of
// the estimated size would keep; or, where that is more, the move back of a vertex that moved
// with an absorbed feature or alone (absorbed_feature_return); `share` of it, the rest of the
// rounds being Taubin's low-pass (lowpass_round). `g` is scratch (the mesh's face geometry is
// computed into it).
void restore_structured_residual(const std::vector<Vec3>& from, const Adjacency& adj, double noise,
                                 double share, const ReturnParts& parts, int threads, FaceGeometry& g,
                                 TriMesh& mesh) {
  const bool any_return = parts.absorbed_features || parts.lone_moves;
  compute_face_geometry(mesh, threads, g);
  std::vector<Vec3> normals;
  vertex_normals(mesh, adj, g, threads, normals);
  std::vector<double> removed(mesh.vertex_count()), averaged;
  parallel_for(removed.size(), threads,
               [&](std::size_t v) { removed[v] = normals[v].dot(from[v] - mesh.positions[v]); });
  for (int pass = 0; pass < kResidualPasses; ++pass) {
    ring_average(adj, removed, threads, averaged);
    removed.swap(averaged);
  }
  const std::vector<double> gains = averaging_gains(adj, threads);
  const std::vector<Vec3> rounds = any_return ? mesh.positions : std::vector<Vec3>();  // read, not written
  parallel_for(removed.size(), threads, [&](std::size_t v) {
    if (adj.fixed[v]) return;
    const double threshold = kResidualSigmas * noise * gains[v], x = removed[v];
    const double back = x > threshold ? x - threshold : (x < -threshold ? x + threshold : 0.0);
    const Vec3 feature =
        any_return ? absorbed_feature_return(from, rounds, adj, noise, parts, v) : Vec3::Zero();
    mesh.positions[v] += share * (feature.squaredNorm() > back * back ? feature : Vec3(back * normals[v]));
  });
}

// Per vertex, 1 where it is on a boundary and on no non-manifold edge.
std::vector<uint8_t> boundary_vertices(const Adjacency& adj) {
  std::vector<uint8_t> boundary(adj.vertex_count(), 0);
  for (std::size_t v = 0; v < boundary.size(); ++v) {
    if (!adj.fixed[v]) continue;
    const auto first = adj.edge_face_count.begin() + adj.neighbor_offsets[v],
               last = adj.edge_face_count.begin() + adj.neighbor_offsets[v + 1];
    boundary[v] = std::all_of(first, last, [](uint32_t faces) { return faces <= 2; });
  }
  return boundary;
}

// The vertices the round's update must not move: non-manifold ones, and boundary ones whose
// faces meet at a feature (two of their filtered normals further apart than `feature_distance`).
// Any other boundary vertex goes to the planes of its own faces like an interior one: those lie
// on its side of the boundary, and the update moves it along their normals, not across the
// boundary. Where its faces meet at a feature, the planes meet in a line that nothing holds it
// on (with every boundary vertex moving, the open box's Hd_sym rose from 36.25 to 41.95e-3,
// above the noisy input's).
void hold_vertices(const Adjacency& adj, const std::vector<uint8_t>& boundary,
                   const std::vector<Vec3>& normals, double feature_distance, int threads,
                   std::vector<uint8_t>& held) {
  held.resize(adj.vertex_count());
  parallel_for(held.size(), threads, [&](std::size_t v) {
    held[v] = adj.fixed[v];
    if (!boundary[v]) return;
    const uint32_t b = adj.face_offsets[v], e = adj.face_offsets[v + 1];
    for (uint32_t s = b; s < e; ++s)
      for (uint32_t t = s + 1; t < e; ++t)
        if ((normals[adj.face_ids[s]] - normals[adj.face_ids[t]]).norm() > feature_distance) return;
    held[v] = 0;
  });
}

NoiseParts noise_parts(const AdaptiveOptions& o) {
  return {o.use_second_difference_noise, o.use_face_pair_noise};
}

// The scales a run works in, measured on its input.
struct RunScales {
  double noise = 0;             // along the normal, in length units
  double target = 0;            // the discrepancy stop's RMS movement
  double sigma_s = 0;           // the range sigma (widened on a curved mesh)
  double feature_distance = 0;  // normals further apart are on two sides of a feature (range_cutoff)
  double cutoff_distance = 0;   // the filter's cut: the same in the range sigma in use
  double noise_distance = 0;    // the normal difference the noise explains (noise_cutoff)
  double curved = 0;            // curved_share of the input
  double lowpass = 0;           // how far the rounds are Taubin's low-pass (CurvedShares)
  double sharp = 1;             // how far the mesh has sharp bends (CurvedShares)
};

// kCancelled when `control` cancels: each measure is a pass over the whole mesh (together about
// a second at 1M triangles), so a cancel is looked at after each.
StatusOr<RunScales> measure_scales(const TriMesh& input, const AdaptiveOptions& o, const FilterSetup& setup,
                                   const RunControl& control) {
  if (control.cancelled()) return Cancelled();
  RunScales scales;
  // The floor (a millionth of the face spacing) keeps the rules below defined on a noise-free
  // mesh, whose estimate can be exactly 0; it moves nothing visible.
  const NoiseEstimates estimates = noise_estimates(input, setup.adj, setup.geometry, control.threads);
  scales.noise = std::max(noise_of(estimates, noise_parts(o)), kNoiseFloor * setup.unit);
  if (control.cancelled()) return Cancelled();
  // Measured for the plane cut too, which stands only on meshes that are not curved, for the
  // white share, which stands only on meshes with sharp bends, and for the shape share, which
  // stands down on creased ones.
  double uncreased = 1.0;
  if (o.use_curved_range || o.use_plane_cut || o.use_curved_lowpass || o.use_white_share ||
      o.use_shape_share) {
    const CurvedShares shares = curved_shares(input, setup.adj, control, o.use_crease_lines);
    scales.lowpass = shares.lowpass;
    scales.sharp = shares.sharp;
    scales.curved = widening_share(shares, o.use_smooth_shapes);
    uncreased = shares.uncreased;
  }
  if (control.cancelled()) return Cancelled();
  // A creased mesh's first difference is inflated by its creases, not by shape between them: a
  // 512-triangle octahedron (a third of its vertices on creases) with uniform noise of 0.2 read
  // shape shares of 0.12-0.53 and stopped after 1-3 rounds (five draws: Ea 11.94 -> 5.89 deg,
  // bilateral-normal 1.52). So the share stands down as the mesh reads creased: 0.63 deg.
  const double shape_share = o.use_shape_share ? shape_share_of_target(estimates, setup.unit) : 1.0;
  scales.target = o.discrepancy * scales.noise * (1.0 - uncreased * (1.0 - shape_share));
  const double widening = o.use_curved_range ? scales.curved : 0.0;
  scales.sigma_s = o.sigma_s + widening * std::max(0.0, o.curved_sigma_s - o.sigma_s);
  scales.noise_distance = o.noise_cutoff * scales.noise / setup.unit;
  scales.feature_distance = std::max(o.range_cutoff * o.sigma_s, scales.noise_distance);
  // In range sigmas of the sigma in use: where it widens (2.5 x 1.0 on a fully curved mesh, above
  // any normal difference), a shape bent 30-70 degrees between faces in tight spots is not cut
  // at 52 degrees, where the noise put some pairs over and others not and the rounds sharpened
  // the bends (the corpus bunny at 0.3: crease error 23.1 -> 19.3 deg; torus at 0.3: Ea 5.60 -> 4.40).
  scales.cutoff_distance = o.use_widened_cutoff
                               ? std::max(o.range_cutoff * scales.sigma_s, scales.noise_distance)
                               : scales.feature_distance;
  return scales;
}

// One round of the bilateral filter (normal_passes) and the vertex update (vertex_passes), with
// its kernel and the buffers it keeps across rounds: no round allocates.
class FilterRound {
 public:
  FilterRound(const FilterSetup& setup, const AdaptiveOptions& o, const RunScales& scales)
      : setup_(setup), o_(o), scales_(scales), kernel_{setup.unit, scales.sigma_s} {
    if (o.use_range_cutoff) kernel_.max_normal_distance = scales.cutoff_distance;
    plane_cut_ = o.use_range_cutoff && o.use_plane_cut && scales.curved == 0.0 &&
                 scales.noise_distance < scales.feature_distance;
    if (plane_cut_) {
      kernel_.on_plane = &on_plane_;
      kernel_.plane_max_normal_distance = scales.noise_distance;
    }
    if (o.use_moving_boundary) boundary_ = boundary_vertices(setup.adj);
    // A closed mesh (the usual case) has none: its update holds adj.fixed, with no pass per round.
    moving_boundary_ = std::find(boundary_.begin(), boundary_.end(), 1) != boundary_.end();
  }
  FilterRound(const FilterRound&) = delete;
  FilterRound& operator=(const FilterRound&) = delete;

  // Filters the face normals of `g`, the geometry of `mesh`, and moves `mesh` towards them.
  void run(const FaceGeometry& g, int team, TriMesh& mesh) {
    normals_ = g.normals;
    next_.resize(normals_.size());
    if (plane_cut_) {
      ring_agreement(setup_.ring, normals_, scales_.noise_distance, team, agreement_);
      mark_faces_on_plane(agreement_, kPlaneShare, team, on_plane_);
      if (o_.use_fold_sides) {
        if (input_normals_.empty()) input_normals_ = normals_;  // the first round's
        mark_fold_sides(setup_.ring, normals_, input_normals_, agreement_, scales_.noise_distance, team,
                        on_plane_);
      }
    }
    for (int p = 0; p < o_.normal_passes; ++p) {
      bilateral_normal_pass(setup_.ring, g, normals_, kernel_, team, normals_, next_, bilateral_);
      normals_.swap(next_);
    }
    const Adjacency& adj = setup_.adj;
    if (moving_boundary_) hold_vertices(adj, boundary_, normals_, scales_.feature_distance, team, held_);
    for (int p = 0; p < o_.vertex_passes; ++p)
      vertex_update_from_normals(mesh, adj, moving_boundary_ ? held_ : adj.fixed, normals_, team, buffers_);
  }

  // Frees the buffers before the passes after the rounds allocate theirs.
  void release() {
    std::vector<Vec3>().swap(normals_);
    std::vector<Vec3>().swap(next_);
    std::vector<Vec3>().swap(input_normals_);
    std::vector<double>().swap(agreement_);
    bilateral_ = {};
    buffers_ = {};
  }

 private:
  const FilterSetup& setup_;
  const AdaptiveOptions& o_;
  const RunScales& scales_;
  BilateralKernel kernel_;
  bool plane_cut_ = false, moving_boundary_ = false;
  std::vector<uint8_t> on_plane_, boundary_, held_;
  std::vector<double> agreement_;
  std::vector<Vec3> normals_, next_, input_normals_;
  BilateralBuffers bilateral_;
  VertexUpdateBuffers buffers_;
};

}  // namespace

StatusOr<DenoiseResult> denoise_adaptive(const TriMesh& input, const AdaptiveOptions& o,
                                         const RunControl& control) {
  MD_RETURN_IF_ERROR(validate_mesh(input));
  if (o.max_outer_iterations < 0 || o.normal_passes < 0 || o.vertex_passes < 0 || !(o.sigma_s > 0) ||
      !(o.discrepancy > 0) || !(o.range_cutoff > 0) || !(o.noise_cutoff >= 0))
    return Unprocessable(
        "adaptive: iterations and passes >= 0, sigma_s, discrepancy and range_cutoff > 0, noise_cutoff >= 0");
  const auto start = Clock::now();
  const int threads = control.threads;
  FilterSetup setup = prepare_filter(input, threads);
  const Adjacency& adj = setup.adj;
  MD_ASSIGN_OR_RETURN(const RunScales scales, measure_scales(input, o, setup, control));
  const double noise = scales.noise;
  double target = scales.target;
  const double input_volume = signed_volume(input);

  TriMesh mesh = input;
  if (o.use_spike_removal &&
      remove_spikes(mesh, adj, {noise, kNoiseFloor * setup.unit, noise_parts(o)}, control) > 0)
    compute_face_geometry(mesh, threads, setup.geometry);
  if (control.cancelled()) return Cancelled();
  const std::vector<Vec3> start_positions = mesh.positions;  // the discrepancy is measured from here
  // How far the rounds are Taubin's low-pass rather than the bilateral filter (lowpass_round).
  const double lowpass = o.use_curved_lowpass ? scales.lowpass : 0.0;
  std::vector<Vec3> start_normals, lowpassed;
  // Without sharp bends the share is 1: no correlation to measure.
  const bool white_share = o.use_discrepancy_stop && o.use_white_share && scales.sharp > 0.0;
  if (lowpass > 0.0 || white_share) vertex_normals(mesh, adj, setup.geometry, threads, start_normals);
  const MoveMetric metric{&start_normals, lowpass};
  FaceGeometry& g = setup.geometry;
  FilterRound filter(setup, o, scales);
  std::vector<Vec3> before;  // kept across rounds, as the filter's buffers are
  std::vector<double> convergence;
  const int total = o.max_outer_iterations;
  DivergenceWatch divergence;
  DriftWatch drift;
  TeamGovernor governor(threads);  // the team of each round (util/team_governor.h)
  IterationClock round_clock;
  for (int it = 0; it < total; ++it) {
    if (control.cancelled()) return Cancelled();
    const int team = governor.team();
    if (it > 0) compute_face_geometry(mesh, team, g);
    before = mesh.positions;
    if (lowpass < 1.0) filter.run(g, team, mesh);
    if (lowpass > 0.0)
      MD_RETURN_IF_ERROR(lowpass_round(before, lowpass, adj, control, team, lowpassed, mesh.positions));
    if (it == 0 && white_share)  // what the first round took says how much of the target is noise
      target *= adaptive::white_share_of_target(
          adaptive::removal_correlation(start_positions, mesh.positions, start_normals, adj), scales.sharp);
    const double moved =
        o.use_discrepancy_stop ? rms_movement(start_positions, mesh.positions, adj, metric) : 0.0;
    const bool reached = o.use_discrepancy_stop && moved >= target;
    const bool drifting = o.use_discrepancy_stop && o.use_drift_stop && drift.drifting(moved, noise);
    if (reached) land_on_target(start_positions, before, target, adj, metric, mesh.positions);
    convergence.push_back(mean_displacement(before, mesh.positions));
    const double step = convergence.back();
    // A divergence found in the same round as a drift still gives back its smallest step.
    const bool stop = reached || (o.use_discrepancy_stop && step < kFixedPoint * noise) ||
                      (o.use_discrepancy_stop && o.use_divergence_stop &&
                       divergence.diverged(step, before, mesh.positions)) ||
                      drifting;
    control.report("denoise", stop ? total : it + 1, total);  // a stop ends the stage
    if (stop) break;
    round_clock.lap(governor);
  }
  std::vector<Vec3>().swap(before);  // the rounds' buffers go before the passes that follow allocate
  std::vector<Vec3>().swap(lowpassed);
  filter.release();
  divergence = {};
  drift = {};
  if (control.cancelled()) return Cancelled();
  if (o.use_fold_repair) unfold_faces(adj, setup.ring, threads, g, mesh);
  if (o.use_residual_restore && lowpass < 1.0)
    restore_structured_residual(start_positions, adj, noise, 1.0 - lowpass,
                                {o.use_absorbed_feature_restore, o.use_lone_move_return}, threads, g, mesh);
  if (o.use_volume_correction && is_closed(adj)) restore_volume(mesh, adj, input_volume, threads);
  return finish_result(std::move(mesh), std::move(convergence), since(start));
}

}  // namespace md
