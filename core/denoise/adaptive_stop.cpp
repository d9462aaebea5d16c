// The stop of `adaptive`'s rounds (adaptive_stop.h).
#include "denoise/adaptive_stop.h"

#include <algorithm>
#include <cmath>

namespace md {
namespace adaptive {

double rms_movement(const std::vector<Vec3>& from, const std::vector<Vec3>& to, const Adjacency& adj,
                    const MoveMetric& metric) {
  double sum = 0.0;
  std::size_t count = 0;
  for (std::size_t v = 0; v < from.size(); ++v) {
    if (adj.fixed[v]) continue;
    const Vec3 move = to[v] - from[v];
    sum += metric.dot(move, move, v);
    ++count;
  }
  return count ? std::sqrt(sum / static_cast<double>(count)) : 0.0;
}

void land_on_target(const std::vector<Vec3>& input, const std::vector<Vec3>& before, double target,
                    const Adjacency& adj, const MoveMetric& metric, std::vector<Vec3>& positions) {
  double a = 0.0, b = 0.0, c = 0.0;
  std::size_t count = 0;
  for (std::size_t v = 0; v < positions.size(); ++v) {
    if (adj.fixed[v]) continue;
    const Vec3 offset = before[v] - input[v], step = positions[v] - before[v];
    a += metric.dot(step, step, v);
    b += 2.0 * metric.dot(offset, step, v);
    c += metric.dot(offset, offset, v);
    ++count;
  }
  if (count == 0 || !(a > 0.0)) return;
  c -= target * target * static_cast<double>(count);  // c < 0: `before` was still short of the target
  const double t = std::clamp((-b + std::sqrt(std::max(b * b - 4.0 * a * c, 0.0))) / (2.0 * a), 0.0, 1.0);
  for (std::size_t v = 0; v < positions.size(); ++v)
    positions[v] = before[v] + t * (positions[v] - before[v]);
}

double removal_correlation(const std::vector<Vec3>& from, const std::vector<Vec3>& to,
                           const std::vector<Vec3>& normals, const Adjacency& adj) {
  const std::size_t n = from.size();
  std::vector<double> removed(n);
  double mean = 0.0;
  for (std::size_t v = 0; v < n; ++v) {
    removed[v] = normals[v].dot(from[v] - to[v]);
    mean += removed[v];
  }
  if (n == 0) return 0.0;
  mean /= static_cast<double>(n);
  double across = 0.0, own = 0.0;  // serial sums: the same order for every thread count
  for (std::size_t v = 0; v < n; ++v) {
    const uint32_t b = adj.neighbor_offsets[v], e = adj.neighbor_offsets[v + 1];
    if (adj.fixed[v] || e == b) continue;
    double ring = 0.0;
    for (uint32_t s = b; s < e; ++s) ring += removed[adj.neighbors[s]] - mean;
    across += (removed[v] - mean) * ring / static_cast<double>(e - b);
    own += (removed[v] - mean) * (removed[v] - mean);
  }
  return own > 0.0 ? across / own : 0.0;
}

namespace {
// A first round that takes noise away leaves, along the normals, the noise less its smoothed
// copy: a high-pass signal whose removal anticorrelates with its ring's, -0.12 to -0.30 on every
// case of the corpus and the bench (-0.12 the cylinder of 7.6:1 triangles, -0.2 most CAD shapes,
// -0.21 to -0.27 the coarse bunny's Taubin pairs). A first round that also takes shape (a bend
// the rounds round, a tip they sink: smooth at the ring's scale) adds a removal that agrees with
// its ring: the bench's bunny subdivided once +0.21 at sigma 0.05 (-0.04 at 0.1), its sphere
// with six tight bumps +0.55 and +0.32, the bumpy sphere of 512 triangles +0.11 at 0.1. There the
// discrepancy target, which counts all movement as noise, flattens the detail: the subdivided
// bunny at 0.05 left its edges bent over 30 degrees 3.9-4.8 degrees too flat on average (crease
// error 5.00 -> 5.76 deg on the bench's draw, worse than the input on 19 of 20 draws). So the
// target shrinks linearly from kNoiseCorrelation to nothing at kShapeCorrelation, beyond which the
// round took as much shape as noise. Outputs of the bench worse than their input over 20 draws: 64
// without; 18 / 25 / 27 / 30 / 35 with kShapeCorrelation 0.5 / 0.6 / 0.65 / 0.7 / 0.8, the lower
// ones by leaving the tight bumps at 0.05 as they came (README "The adaptive method", step 4). It
// stands down on shapes without sharp bends (CurvedShares::sharp), whose first round's correlated
// removal is a gentle bend that costs less normal error than the noise the rest of the target
// takes: a sphere with wide bumps at 0.05 correlates 0.30, like the subdivided bunny.
constexpr double kNoiseCorrelation = -0.1, kShapeCorrelation = 0.65;
}  // namespace

double white_share_of_target(double correlation, double sharp) {
  const double share =
      std::clamp((kShapeCorrelation - correlation) / (kShapeCorrelation - kNoiseCorrelation), 0.0, 1.0);
  return 1.0 - sharp * (1.0 - share);
}

namespace {
// The rounds of a filter that converges take shorter and shorter steps. On triangles much
// thinner than the noise is high (the bench's cylinder of 7.6:1 triangles at sigma 0.2) the
// vertex update drifts instead: after some twenty rounds the step grows round after round, and
// each such round adds error (its Ea 9.8 deg after 20 rounds, 15.6 after the 49 the discrepancy
// stop ran; Hd_sym 32.6 and 92.1e-3, the noisy input's 67.5). A step above kDivergenceRise x the
// smallest so far for kDivergenceRounds rounds in a row is taken for that drift, and the positions
// after the smallest step are given back. Elsewhere a rise lasts at most 4 rounds (the bench's
// graded cube: 1.31, 1.18, 1.30, 1.11 x), most a single round (1.2-1.6 x, on CAD shapes at
// sigma 0.5); rises of 1.1-1.3 x over 4-8 rounds change the same case and no other (README).
constexpr double kDivergenceRise = 1.2;
constexpr int kDivergenceRounds = 5;

// The discrepancy stop takes the rounds' movement from the start for noise taken away. Where they
// converge, that movement rises while the noise goes and then levels off (the bench's cube with
// 3D noise at 0.2: 0.86 x the noise estimate at round 8, 0.88 at 40; the corpus sphere at 0.2:
// 1.21 and 1.25), and the later rounds still improve the result. On shapes with narrow curved
// strips or cut corners (the FanDisk's fillets, the chamfer block, the cube with a corner cut)
// the filter goes on moving those at a steady rate, faceting them: the movement grows by about
// 0.01 x the noise a round until it meets the target (the FanDisk with 3D noise: 0.92 at round
// 8, 1.23 at 40, the target 1.3 at round 50), and every figure gets worse from about round 10
// (Ea 1.51 -> 1.96 deg, Hd_sym above the input's on 10 of 20 draws). That is drift, not noise
// taken away: the rounds stop once the last kDriftWindow of them added more than kDriftRate x
// the noise a round to the movement without slowing down (at least kDriftKeep x what the window
// before added; the rise of the first rounds slows fast). A window of 4 also stopped the cube
// whose corner cut is one vertex's ring half-way through the rounds that absorb its facet, before
// the residual pass can give it back (Hd_sym 2.15 x the input's on one of 10 seeds); 6 changes 2
// of 40 seeds there (mean Hd_sym 1.007 x the input's, 1.010 without). Swept (README): rates
// 0.003-0.0075 and windows 5-6 give the same counts over the bench's draws (72-73 outputs worse
// than their input, 84 without), a window of 8 75, a keep of 1.0 83.
constexpr double kDriftRate = 0.005;
constexpr int kDriftWindow = 6;
constexpr double kDriftKeep = 0.8;
}  // namespace

bool DivergenceWatch::diverged(double step, const std::vector<Vec3>& before, std::vector<Vec3>& positions) {
  if (rounds_++ == 0 || step < smallest_) {
    smallest_ = step;
    rising_ = 0;
    saved_ = false;  // the smallest step's positions are `positions`, saved at the next round
    return false;
  }
  if (!saved_) best_ = before;  // the round before this one took the smallest step
  saved_ = true;
  rising_ = step > kDivergenceRise * smallest_ ? rising_ + 1 : 0;
  if (rising_ < kDivergenceRounds) return false;
  positions = best_;
  return true;
}

bool DriftWatch::drifting(double movement, double noise) {
  movement_.push_back(movement);
  const std::size_t k = movement_.size(), w = kDriftWindow;
  if (k <= 2 * w) return false;
  const double last = movement_[k - 1] - movement_[k - 1 - w];
  const double before = movement_[k - 1 - w] - movement_[k - 1 - 2 * w];
  return last > static_cast<double>(w) * kDriftRate * noise && last >= kDriftKeep * before;
}

}  // namespace adaptive
}  // namespace md
