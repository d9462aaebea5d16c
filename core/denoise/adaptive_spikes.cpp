#include "denoise/adaptive_spikes.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "denoise/adaptive_regime.h"
#include "denoise/face_ops.h"
#include "util/parallel.h"

namespace md {
namespace adaptive {

namespace {

// Two tests find spikes; a pass moves a vertex onto the quadric when the first finds it, else
// onto its 1-ring's plane when the second does.
//
// The quadric test: a vertex far off a robust quadric through its 2-ring, while the quadric
// fits that 2-ring to within the noise (a smooth sheet, curved or not). The fit is robust
// (Tukey's biweight), so that other spikes in the 2-ring get no weight: at 10 % spikes, a 2-ring
// of 18 vertices holds two on average, and on a torus the plane test alone found 39-65 of about
// 200 spikes on 16 of 20 draws (bench/robustness --seeds), which left the filter's stop to
// measure the remaining spikes' movement as noise removed. A crease or a corner is no spike:
//  - the quadric cannot follow both sides of a crease, so the vertices along the crease line
//    sit off it to the same side as the vertex (two of its 1-ring), where the neighbours of a
//    spike sit on it. One neighbour off to the same side makes a pair of spikes, taken when each
//    finds the other so;
//  - at a corner, and on a crease whose line the fit does follow, the quadric bends with the
//    1-ring (by 37-49 degrees at the corners of the bench's cube of 8 that it took for spikes
//    without the bound), where a sheet that a 2-ring samples bends little (the bench's torus with
//    spikes: 12.7 degrees at the median, 16.4 at the 99th percentile of its vertices): past
//    kMaxBendDeg the fit is no sheet.
//    Over 20 draws of the shapes of tests/methods/test_adaptive_spikes.cpp, at noise 0.1 and 0.2,
//    no crease or corner vertex moves at 20 degrees that the plane test alone leaves; at 30, one
//    of the octahedron's at each noise; without the bound, up to 4 per shape, and the bench's
//    cube with a corner cut of one ring lost a corner on 4 of 20 draws.
//
// The plane test, where the 2-ring is too small for a quadric or the quadric does not fit: a
// vertex far off the plane of its 1-ring while that ring is flat to within the noise and lies on
// the plane of the ring beyond it (the 2-ring). Along a crease the 1-ring bends, and at a corner
// whose 1-ring is flat (the apex of an octahedron) the 1-ring sits off the 2-ring's plane, so
// neither is taken for a spike.
//
// Gaussian noise puts a vertex 4 deviations off a plane with probability 6e-5 (the plane test);
// the quadric follows the noise more (6 coefficients from about 18 vertices), and at 4-5
// deviations, before the two conditions above, it took noisy vertices on creases for spikes
// (bench/robustness's L block and FanDisk at 0.1); it asks for 6 (with them, 5 changes the
// bench's figures over 20 draws in the second decimal only).
constexpr double kSpikeSigmas = 4.0;
constexpr double kQuadricSpikeSigmas = 6.0;
constexpr double kOnPlaneSigmas = 2.0;
constexpr double kTukeyWidth = 4.685;  // x the residual scale: the biweight's usual constant
constexpr int kRobustIterations = 6;
// The quadric test runs only where bend_free_umbrella exceeds this many deviations: a spike 6
// deviations off exceeds 5 (5/6 of its height, when a neighbour spike pulls its ring's centroid
// towards it), and the fits drop from half of the vertices to 8 % (bench/robustness's cases).
constexpr double kScreenSigmas = 3.0;
constexpr std::size_t kMinQuadricPoints = 10;
constexpr double kMaxBendDeg = 20.0;    // across the 1-ring, between the quadric's normals
constexpr double kSameSideShare = 0.5;  // a neighbour this share of the vertex's offset off is with it
constexpr int kSpikePasses = 5;         // a spike next to another may be found only once that one is gone
constexpr uint32_t kNoPartner = UINT32_MAX;
constexpr int kSpikeSearches = 4;
constexpr double kSpikeNoiseFall = 0.8;

// What a pass found at one vertex.
struct SpikeTest {
  Vec3 quadric_move = Vec3::Zero();  // onto the quadric; zero when the quadric test finds no spike
  uint32_t partner = kNoPartner;     // the other spike of a pair, which must find this one
  Vec3 plane_move = Vec3::Zero();    // onto the 1-ring's plane, when the plane test finds a spike
};

// Least-squares plane through `points`: centre and unit normal.
std::pair<Vec3, Vec3> fit_plane(const std::vector<Vec3>& points) {
  Vec3 centre = Vec3::Zero();
  for (const Vec3& p : points) centre += p;
  centre /= static_cast<double>(points.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const Vec3& p : points) scatter.noalias() += (p - centre) * (p - centre).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
  solver.computeDirect(scatter);
  return {centre, solver.eigenvectors().col(0)};
}

double median_distance(const std::vector<Vec3>& points, const Vec3& centre, const Vec3& normal,
                       std::vector<double>& scratch) {
  scratch.clear();
  for (const Vec3& p : points) scratch.push_back(std::abs(normal.dot(p - centre)));
  return median_of(scratch);
}

// The 1-ring of v and the vertices of its 2-ring beyond it, as ids.
void gather_rings(const Adjacency& adj, std::size_t v, std::vector<uint32_t>& ring,
                  std::vector<uint32_t>& outer) {
  const uint32_t b = adj.neighbor_offsets[v], e = adj.neighbor_offsets[v + 1];
  ring.assign(adj.neighbors.begin() + b, adj.neighbors.begin() + e);
  outer.clear();
  for (uint32_t j : ring)
    for (uint32_t t = adj.neighbor_offsets[j]; t < adj.neighbor_offsets[j + 1]; ++t)
      outer.push_back(adj.neighbors[t]);
  std::sort(outer.begin(), outer.end());
  outer.erase(std::unique(outer.begin(), outer.end()), outer.end());
  outer.erase(
      std::remove_if(outer.begin(), outer.end(),
                     [&](uint32_t u) { return u == v || std::binary_search(ring.begin(), ring.end(), u); }),
      outer.end());  // the 1-ring is ascending (Adjacency::neighbors)
}

using Row = Eigen::Matrix<double, 6, 1>;
using Normal6 = Eigen::Matrix<double, 6, 6>;

// A robust quadric height field through the 2-ring of a vertex, over the 2-ring's plane.
struct QuadricFit {
  Vec3 normal = Vec3::Zero();  // the height direction
  double offset = 0.0;         // the vertex's height over the quadric
  double threshold = 0.0;      // the offset beyond which the vertex is a spike
};

// The fit at v over `ids` (its 2-ring, its 1-ring last, `ring_size` of them), with each one's
// residual and weight; false where the 2-ring is too small or degenerate for it, or where the
// quadric does not fit it to within the noise or bends across the 1-ring (a crease, a corner).
bool fit_quadric(const TriMesh& mesh, std::size_t v, const std::vector<uint32_t>& ids, std::size_t ring_size,
                 double noise, QuadricFit& fit, std::vector<double>& residuals,
                 std::vector<double>& weights) {
  thread_local std::vector<Vec3> points;
  thread_local std::vector<Row> rows;
  thread_local std::vector<double> heights, scratch;
  const std::size_t n = ids.size();
  if (n < kMinQuadricPoints) return false;
  points.clear();
  for (uint32_t u : ids) points.push_back(mesh.positions[u]);
  // Centred on v and scaled to the ring's size, so that the normal equations stay well
  // conditioned at any mesh size.
  const Vec3 at = mesh.positions[v];
  fit.normal = fit_plane(points).second;
  const Vec3 t1 = fit.normal.unitOrthogonal(), t2 = fit.normal.cross(t1);
  double radius = 0.0;
  for (const Vec3& p : points) radius += (p - at).squaredNorm();
  radius = std::sqrt(radius / static_cast<double>(n));
  if (!(radius > 0.0)) return false;
  rows.resize(n);
  heights.resize(n);
  residuals.resize(n);
  weights.assign(n, 1.0);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 d = points[i] - at;
    const double x = t1.dot(d) / radius, y = t2.dot(d) / radius;
    rows[i] << 1.0, x, y, x * x, x * y, y * y;
    heights[i] = fit.normal.dot(d);
  }
  Row coef = Row::Zero();
  Eigen::LDLT<Normal6> solver;
  double scale = 0.0;
  for (int iteration = 0; iteration < kRobustIterations; ++iteration) {
    Normal6 normal_matrix = Normal6::Zero();
    Row rhs = Row::Zero();
    for (std::size_t i = 0; i < n; ++i) {
      normal_matrix.noalias() += weights[i] * rows[i] * rows[i].transpose();
      rhs.noalias() += weights[i] * heights[i] * rows[i];
    }
    solver.compute(normal_matrix);
    if (solver.info() != Eigen::Success || !(solver.rcond() > 1e-10)) return false;
    coef = solver.solve(rhs);
    scratch.clear();
    for (std::size_t i = 0; i < n; ++i) {
      residuals[i] = heights[i] - rows[i].dot(coef);
      scratch.push_back(std::abs(residuals[i]));
    }
    scale = 1.4826 * median_of(scratch);
    const double cut = kTukeyWidth * std::max(scale, noise);
    for (std::size_t i = 0; i < n; ++i) {
      const double u = residuals[i] / cut;
      weights[i] = std::abs(u) < 1.0 ? (1.0 - u * u) * (1.0 - u * u) : 0.0;
    }
  }
  if (scale > kOnPlaneSigmas * noise) return false;  // the 2-ring is no smooth sheet
  // The quadric's normal at v and at its 1-ring: (-h_x, -h_y, 1) in the frame, h_x and h_y
  // in units of the radius, which cancel in the angle.
  const Eigen::Vector3d at_v(-coef[1], -coef[2], radius);
  for (std::size_t i = n - ring_size; i < n; ++i) {
    const double x = rows[i][1], y = rows[i][2];
    const Eigen::Vector3d at_ring(-(coef[1] + 2.0 * coef[3] * x + coef[4] * y),
                                  -(coef[2] + coef[4] * x + 2.0 * coef[5] * y), radius);
    if (at_v.normalized().dot(at_ring.normalized()) < std::cos(kMaxBendDeg * std::numbers::pi / 180.0))
      return false;  // the quadric bends around a crease or a corner
  }
  const Row origin = Row::Unit(0);
  const double leverage = origin.dot(solver.solve(origin));  // the variance of coef[0] / sigma^2
  fit.offset = -coef[0];  // v sits at height 0 of its frame, the quadric at coef[0]
  fit.threshold = kQuadricSpikeSigmas * std::max(scale, noise) * std::sqrt(1.0 + leverage);
  return true;
}

// The quadric test at v, over `ids` (the 2-ring, its 1-ring last, `ring_size` of them).
void quadric_test(const TriMesh& mesh, std::size_t v, const std::vector<uint32_t>& ids, std::size_t ring_size,
                  double noise, SpikeTest& test) {
  thread_local std::vector<double> residuals, weights;
  QuadricFit fit;
  if (!fit_quadric(mesh, v, ids, ring_size, noise, fit, residuals, weights) ||
      !(std::abs(fit.offset) > fit.threshold))
    return;
  uint32_t partner = kNoPartner;
  for (std::size_t i = ids.size() - ring_size; i < ids.size(); ++i) {
    if (!(residuals[i] * fit.offset > 0.0 && std::abs(residuals[i]) > kSameSideShare * std::abs(fit.offset)))
      continue;
    if (partner != kNoPartner) return;  // two neighbours off with v: a crease line, or more than a pair
    partner = ids[i];
  }
  test.quadric_move = -fit.offset * fit.normal;
  test.partner = partner;
}

// The plane test at v (`ring` and `outer` as gather_rings gives them).
Vec3 plane_move(const TriMesh& mesh, std::size_t v, const std::vector<uint32_t>& ring_ids,
                const std::vector<uint32_t>& outer_ids, double noise) {
  thread_local std::vector<Vec3> ring, outer;
  thread_local std::vector<double> scratch;
  if (outer_ids.size() < 3) return Vec3::Zero();
  ring.clear();
  for (uint32_t u : ring_ids) ring.push_back(mesh.positions[u]);
  outer.clear();
  for (uint32_t u : outer_ids) outer.push_back(mesh.positions[u]);
  const auto [centre, normal] = fit_plane(ring);
  double ring_sq = 0.0;
  for (const Vec3& p : ring) ring_sq += normal.dot(p - centre) * normal.dot(p - centre);
  const double limit = kOnPlaneSigmas * noise;
  if (std::sqrt(ring_sq / static_cast<double>(ring.size())) > limit)
    return Vec3::Zero();  // the ring bends: a crease
  const auto [outer_centre, outer_normal] = fit_plane(outer);
  if (median_distance(ring, outer_centre, outer_normal, scratch) > limit)
    return Vec3::Zero();  // a corner's apex
  const double offset = normal.dot(mesh.positions[v] - centre);
  const double k = static_cast<double>(ring.size());
  return std::abs(offset) > kSpikeSigmas * noise * std::sqrt(1.0 + 1.0 / k) ? Vec3(-offset * normal)
                                                                            : Vec3::Zero();
}

// r_v = n_v . (p_v - the centroid of its 1-ring), n_v the area-weighted vertex normal.
void normal_umbrellas(const TriMesh& mesh, const Adjacency& adj, int threads, FaceGeometry& g,
                      std::vector<Vec3>& normals, std::vector<double>& out) {
  compute_face_geometry(mesh, threads, g);
  vertex_normals(mesh, adj, g, threads, normals);
  out.resize(mesh.vertex_count());
  parallel_for(mesh.vertex_count(), threads, [&](std::size_t v) {
    const uint32_t b = adj.neighbor_offsets[v], e = adj.neighbor_offsets[v + 1];
    Vec3 centroid = Vec3::Zero();
    for (uint32_t s = b; s < e; ++s) centroid += mesh.positions[adj.neighbors[s]];
    out[v] = e > b ? normals[v].dot(mesh.positions[v] - centroid / static_cast<double>(e - b)) : 0.0;
  });
}

// The screen of the quadric test: v's r less the mean of its 1-ring's, which cancels the
// surface's smooth bend (each vertex of a curved sheet sits off its ring's centroid by about the
// same), so that only vertices that stand out of their surroundings are fitted.
double bend_free_umbrella(const Adjacency& adj, const std::vector<double>& umbrella, std::size_t v) {
  const uint32_t b = adj.neighbor_offsets[v], e = adj.neighbor_offsets[v + 1];
  double mean = 0.0;
  for (uint32_t s = b; s < e; ++s) mean += umbrella[adj.neighbors[s]];
  return std::abs(umbrella[v] - mean / static_cast<double>(e - b));
}

SpikeTest spike_test(const TriMesh& mesh, const Adjacency& adj, const std::vector<double>& umbrella,
                     std::size_t v, double noise) {
  thread_local std::vector<uint32_t> ring, outer, ids;
  SpikeTest test;
  if (adj.fixed[v] || adj.neighbor_offsets[v + 1] - adj.neighbor_offsets[v] < 3) return test;
  gather_rings(adj, v, ring, outer);
  ids.assign(outer.begin(), outer.end());
  ids.insert(ids.end(), ring.begin(), ring.end());
  if (bend_free_umbrella(adj, umbrella, v) > kScreenSigmas * noise)
    quadric_test(mesh, v, ids, ring.size(), noise, test);
  test.plane_move = plane_move(mesh, v, ring, outer, noise);
  return test;
}

// The move a pass makes at v: the quadric's when v is a spike alone or one of a pair that finds
// each other, else the plane test's.
Vec3 accepted_move(const std::vector<SpikeTest>& tests, std::size_t v) {
  const SpikeTest& t = tests[v];
  if (!t.quadric_move.isZero(0.0)) {
    if (t.partner == kNoPartner) return t.quadric_move;
    const SpikeTest& p = tests[t.partner];
    if (p.partner == v && !p.quadric_move.isZero(0.0)) return t.quadric_move;
  }
  return t.plane_move;
}

// Marks every vertex within one edge of a marked one, in place.
void dilate(const Adjacency& adj, int threads, std::vector<uint8_t>& marked, std::vector<uint8_t>& scratch) {
  scratch.resize(marked.size());
  parallel_for(marked.size(), threads, [&](std::size_t v) {
    uint8_t any = marked[v];
    for (uint32_t s = adj.neighbor_offsets[v]; s < adj.neighbor_offsets[v + 1] && !any; ++s)
      any = marked[adj.neighbors[s]];
    scratch[v] = any;
  });
  marked.swap(scratch);
}

// The passes of one search in `noise`.
std::size_t remove_spikes_in(TriMesh& mesh, const Adjacency& adj, double noise, const RunControl& control) {
  const int threads = control.threads;
  const std::size_t n = mesh.vertex_count();
  std::vector<SpikeTest> tests(n);
  std::vector<Vec3> moves(n), normals;
  std::vector<double> umbrella;
  FaceGeometry g;
  // A test reads v's 2-ring and the screen its 2-ring's umbrellas, so after the first pass only
  // vertices within two edges of a moved one can change their result.
  std::vector<uint8_t> stale(n, 1), scratch;
  std::size_t moved_total = 0;
  for (int pass = 0; pass < kSpikePasses && !control.cancelled(); ++pass) {
    normal_umbrellas(mesh, adj, threads, g, normals, umbrella);
    parallel_for(n, threads, [&](std::size_t v) {
      if (stale[v]) tests[v] = spike_test(mesh, adj, umbrella, v, noise);
    });
    parallel_for(n, threads, [&](std::size_t v) { moves[v] = accepted_move(tests, v); });
    std::size_t moved = 0;
    for (std::size_t v = 0; v < n; ++v) {
      stale[v] = !moves[v].isZero(0.0);
      if (!stale[v]) continue;
      mesh.positions[v] += moves[v];
      ++moved;
    }
    moved_total += moved;
    if (moved == 0) break;
    dilate(adj, threads, stale, scratch);
    dilate(adj, threads, stale, scratch);
  }
  return moved_total;
}

}  // namespace

// At 10 % spikes of one edge, the bench's cube has a noise estimate of 0.03 where its surface
// has none, and its spikes stand 4.75 of those deviations off, below the quadric test's 6: the
// search in the estimate without the spikes found finds the rest. It is repeated while the
// estimate falls below kSpikeNoiseFall x the last; a few Gaussian outliers taken back leave it
// where it was. The filter's own noise stays the input's estimate: in the one without the spikes
// its stop came earlier and left more of the spikes the search could not tell (bench/robustness
// over 20 draws: the cube with spikes worse than its input on 20 draws, the torus on 13).
std::size_t remove_spikes(TriMesh& mesh, const Adjacency& adj, const SpikeNoise& spike_noise,
                          const RunControl& control) {
  const int threads = control.threads;
  double noise = spike_noise.noise;
  std::size_t moved = 0;
  FaceGeometry g;
  for (int search = 0; search < kSpikeSearches; ++search) {
    const std::size_t found = remove_spikes_in(mesh, adj, noise, control);
    moved += found;
    if (found == 0 || control.cancelled()) break;
    compute_face_geometry(mesh, threads, g);
    const double without =
        std::max(noise_of(noise_estimates(mesh, adj, g, threads), spike_noise.parts), spike_noise.floor);
    if (!(without < kSpikeNoiseFall * noise)) break;
    noise = without;
  }
  return moved;
}

}  // namespace adaptive
}  // namespace md
