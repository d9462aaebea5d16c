// The measurements `adaptive` takes of its input before it filters (adaptive_regime.h).
#include "denoise/adaptive_regime.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "denoise/methods.h"
#include "mesh/interior_edges.h"
#include "util/parallel.h"

namespace md {
namespace adaptive {

double median_of(std::vector<double>& values) {
  if (values.empty()) return 0.0;
  auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), mid, values.end());
  return *mid;
}

void area_normal_sums(const TriMesh& mesh, const Adjacency& adj, const FaceGeometry& g, int threads,
                      std::vector<Vec3>& out) {
  out.resize(mesh.vertex_count());
  parallel_for(mesh.vertex_count(), threads, [&](std::size_t v) {
    Vec3 sum = Vec3::Zero();
    for (uint32_t s = adj.face_offsets[v]; s < adj.face_offsets[v + 1]; ++s)
      sum += g.areas[adj.face_ids[s]] * g.normals[adj.face_ids[s]];
    out[v] = sum;
  });
}

void vertex_normals(const TriMesh& mesh, const Adjacency& adj, const FaceGeometry& g, int threads,
                    std::vector<Vec3>& out) {
  area_normal_sums(mesh, adj, g, threads, out);
  for (Vec3& n : out) {
    const double len = n.norm();
    n = len > 0.0 ? Vec3(n / len) : Vec3::Zero();
  }
}

namespace {

// MAD of values about their median, scaled to a Gaussian's sigma.
double robust_sigma(std::vector<double>& values) {
  if (values.empty()) return 0.0;
  const double centre = median_of(values);
  for (double& x : values) x = std::abs(x - centre);
  return 1.4826 * median_of(values);
}

// z_v = r_v - mean_j r_j over the 1-ring of v, divided by the norm of row v of L L (L x =
// x_v - mean_j x_j), so that i.i.d. noise of deviation s gives every z deviation s. The row is
// accumulated exactly over the mesh's own rings. Vertices with an unusable ring are skipped.
std::vector<double> second_differences(const Adjacency& adj, const std::vector<double>& r,
                                       const std::vector<uint8_t>& usable) {
  const std::size_t n = r.size();
  std::vector<double> z, row;  // row: coefficients of L L at the current vertex, by `slot`
  std::vector<uint32_t> touched, slot(n, UINT32_MAX);
  auto add = [&](uint32_t u, double c) {
    if (slot[u] == UINT32_MAX) {
      slot[u] = static_cast<uint32_t>(row.size());
      row.push_back(0.0);
      touched.push_back(u);
    }
    row[slot[u]] += c;
  };
  auto add_laplacian_row = [&](uint32_t u, double scale) {  // scale x row u of L
    const uint32_t ub = adj.neighbor_offsets[u], ue = adj.neighbor_offsets[u + 1];
    add(u, scale);
    for (uint32_t s = ub; s < ue; ++s) add(adj.neighbors[s], -scale / static_cast<double>(ue - ub));
  };
  for (std::size_t v = 0; v < n; ++v) {
    const uint32_t b = adj.neighbor_offsets[v], e = adj.neighbor_offsets[v + 1];
    if (!usable[v] || !std::all_of(adj.neighbors.begin() + b, adj.neighbors.begin() + e,
                                   [&](uint32_t j) { return usable[j] != 0; }))
      continue;
    touched.clear();
    row.clear();
    double value = r[v];
    add_laplacian_row(static_cast<uint32_t>(v), 1.0);
    for (uint32_t s = b; s < e; ++s) {
      value -= r[adj.neighbors[s]] / static_cast<double>(e - b);
      add_laplacian_row(adj.neighbors[s], -1.0 / static_cast<double>(e - b));
    }
    double gain2 = 0.0;
    for (double c : row) gain2 += c * c;
    for (uint32_t u : touched) slot[u] = UINT32_MAX;
    if (gain2 > 0.0) z.push_back(value / std::sqrt(gain2));
  }
  return z;
}

// The face-pair statistic of the interior edge {p, q} between faces f and h: the part of
// n_f - n_h across the edge, squared, over its gain on i.i.d. noise along the normal at the four
// vertices. Two planes through one line differ only across it, and a height t at vertex k of a
// face turns its normal by t n x e_k / (2A), e_k the edge facing k (to first order), so the
// gain is sum_k (w_k . u)^2 over the coefficients w_k that the two faces give vertex k, u the unit
// vector across the edge in the pair's mean plane. Noise alone makes the statistic sigma^2 times
// a chi-square of one degree. Negative where the pair has a degenerate face; `gain_out` gets the
// gain.
double face_pair_statistic(const TriMesh& mesh, const FaceGeometry& g, uint32_t p, uint32_t q, uint32_t f,
                           uint32_t h, double& gain_out) {
  if (!(g.areas[f] > 0.0) || !(g.areas[h] > 0.0)) return -1.0;
  const Vec3 mean = (g.normals[f] + g.normals[h]).normalized();
  const Vec3 across = mean.cross(mesh.positions[q] - mesh.positions[p]).normalized();
  std::array<uint32_t, 4> vertices{p, q, p, p};
  std::array<double, 4> coefficients{};  // w_k . u for p, q and the two far vertices
  int count = 2;
  auto add_face = [&](uint32_t face, double sign) {
    const Triangle& t = mesh.triangles[face];
    const Vec3& n = g.normals[face];
    for (int k = 0; k < 3; ++k) {
      const Vec3 facing = mesh.positions[t[(k + 1) % 3]] - mesh.positions[t[(k + 2) % 3]];
      const double w = sign * n.cross(facing).dot(across) / (2.0 * g.areas[face]);
      const auto slot = std::find(vertices.begin(), vertices.begin() + count, t[k]) - vertices.begin();
      if (slot == count) vertices[static_cast<std::size_t>(count++)] = t[k];
      coefficients[static_cast<std::size_t>(slot)] += w;
    }
  };
  add_face(f, 1.0);
  add_face(h, -1.0);
  double gain = 0.0;
  for (int k = 0; k < count; ++k)
    gain += coefficients[static_cast<std::size_t>(k)] * coefficients[static_cast<std::size_t>(k)];
  if (!(gain > 0.0) || !std::isfinite(gain)) return -1.0;
  const double d = (g.normals[f] - g.normals[h]).dot(across);
  gain_out = gain;
  return d * d / gain;
}

// The noise from the face-pair statistics: their median over that of a chi-square of one degree
// (0.6745^2). Creases make outliers of their pairs, so it holds while they are fewer than half the
// edges, where the vertex estimates read high when most vertices sit on a crease. With it, the
// turn that noise of that sigma gives the median pair to first order (sigma x the root of the
// median gain, radians): where that is large the normals saturate and the estimate reads low.
constexpr std::size_t kPairSamples = 262144;

FacePairNoise face_pair_noise(const TriMesh& mesh, const Adjacency& adj, const FaceGeometry& g, int threads) {
  // The edges {v, j}, v < j, of every stride-th vertex v (all of them up to kPairSamples edges:
  // the median of that many reads sigma to about 0.2 %, and the pass over all 1.5M edges
  // cost 0.25 s at 1M triangles). One slot per ring slot of those vertices, count then fill, so
  // that each writes its own (the median does not depend on the thread count); the slots of
  // edges that are not theirs stay negative.
  const std::size_t edges = adj.neighbors.size() / 2;
  const std::size_t stride = std::max<std::size_t>(1, edges / kPairSamples);
  const std::size_t sampled = (mesh.vertex_count() + stride - 1) / stride;
  std::vector<std::size_t> first(sampled + 1, 0);
  for (std::size_t k = 0; k < sampled; ++k)
    first[k + 1] = first[k] + adj.neighbor_offsets[k * stride + 1] - adj.neighbor_offsets[k * stride];
  std::vector<double> statistics(first[sampled], -1.0), gains(first[sampled], 0.0);
  parallel_for(sampled, threads, [&](std::size_t k) {
    const auto v = static_cast<uint32_t>(k * stride);
    const uint32_t b = adj.neighbor_offsets[v];
    for (uint32_t s = b; s < adj.neighbor_offsets[v + 1]; ++s) {
      uint32_t faces[2];
      const std::size_t slot = first[k] + (s - b);
      if (adj.neighbors[s] > v && faces_of_edge(mesh, adj, v, s, faces))
        statistics[slot] = face_pair_statistic(mesh, g, v, adj.neighbors[s], faces[0], faces[1], gains[slot]);
    }
  });
  std::size_t kept = 0;
  for (std::size_t s = 0; s < statistics.size(); ++s) {
    if (!(statistics[s] >= 0.0)) continue;
    statistics[kept] = statistics[s];
    gains[kept++] = gains[s];
  }
  statistics.resize(kept);
  gains.resize(kept);
  if (statistics.empty()) return {};
  constexpr double kHalfNormalMedian = 0.6744897501960817;  // Phi^-1(0.75)
  const double sigma = std::sqrt(median_of(statistics)) / kHalfNormalMedian;
  return {sigma, sigma * std::sqrt(median_of(gains))};
}

}  // namespace

NoiseEstimates noise_estimates(const TriMesh& mesh, const Adjacency& adj, const FaceGeometry& g,
                               int threads) {
  std::vector<Vec3> normals;
  vertex_normals(mesh, adj, g, threads, normals);
  const std::size_t n = mesh.vertex_count();
  std::vector<double> r(n, 0.0), first;
  std::vector<uint8_t> usable(n, 0);
  for (std::size_t v = 0; v < n; ++v) {
    const uint32_t b = adj.neighbor_offsets[v], e = adj.neighbor_offsets[v + 1];
    if (adj.fixed[v] || e - b < 3 || normals[v].isZero(0.0)) continue;
    Vec3 mean = Vec3::Zero();
    for (uint32_t s = b; s < e; ++s) mean += mesh.positions[adj.neighbors[s]];
    mean /= static_cast<double>(e - b);
    r[v] = normals[v].dot(mesh.positions[v] - mean);
    usable[v] = 1;
    first.push_back(r[v] /
                    std::sqrt(1.0 + 1.0 / static_cast<double>(e - b)));  // divided by the row norm of L
  }
  std::vector<double> second = second_differences(adj, r, usable);
  const std::size_t samples = first.size();
  return {robust_sigma(first), robust_sigma(second), face_pair_noise(mesh, adj, g, threads), samples};
}

double noise_of(const NoiseEstimates& e, NoiseParts parts) {
  // Each vertex estimate errs only upwards (curvature, creases): take the lower.
  double noise = parts.second_difference ? std::min(e.first, e.second) : e.first;
  if (!parts.face_pairs || !(e.pairs.sigma > 0.0)) return noise;
  const double linear =
      std::clamp((kNonlinearTurn - e.pairs.turn) / (kNonlinearTurn - kLinearTurn), 0.0, 1.0);
  return (1.0 - linear) * noise + linear * std::min(noise, kFacePairCap * e.pairs.sigma);
}

// The share of the discrepancy target that the stop keeps on a coarse curved mesh, the coarse
// organic family of bench/robustness: a few thousand triangles over a curved shape, bent by tens of
// degrees between faces. There the filter's movement also takes shape away, and the target made
// for noise alone flattens real detail (the corpus bunny at sigma 0.1: crease error 8.9 deg in,
// 17.2 out). Two measurements say a mesh is one:
//  - its roughness at the ring's scale is partly shape: the second-difference estimate (which
//    cancels smooth bends) is below the first by more than their sampling spread, one deviation
//    of the difference of two MAD estimates from n samples, sqrt(2) x 1.16 / sqrt(n) (0.95 at
//    the corpus's 1,026-vertex octahedron, whose 0.96 at sigma 0.5 is that spread);
//  - that shape bends a lot between faces: sqrt(first^2 - second^2), the shape's part of the
//    first difference, is a large share of the face spacing. A finely tessellated smooth shape
//    at low noise has the first without the second (its ratio can be 0.58), and there the whole
//    target is right: the filter removes noise, not shape (a 48 x 24 torus at noise 0.05: Ea
//    0.71 deg with it, 3.38 with the shorter stop).
// The target shrinks by (ratio / spread)^(kShapeExponent x g), g rising from 0 to 1 as the bend
// goes from kFineBend to kCoarseBend: the corpus bunny's 0.72 and 0.86 at sigma 0.1 and 0.2 take
// it to 0.09 and 0.39 (swept in README).
namespace {
constexpr double kMadSpread = 1.64;
constexpr double kShapeExponent = 8.0;
constexpr double kFineBend = 0.07, kCoarseBend = 0.10;  // x the face spacing
}  // namespace

double shape_share_of_target(const NoiseEstimates& e, double unit) {
  if (!(e.first > e.second) || e.samples == 0 || !(unit > 0)) return 1.0;
  const double spread = 1.0 - kMadSpread / std::sqrt(static_cast<double>(e.samples));
  if (!(spread > 0)) return 1.0;
  const double bend = std::sqrt(e.first * e.first - e.second * e.second) / unit;
  const double coarse = std::clamp((bend - kFineBend) / (kCoarseBend - kFineBend), 0.0, 1.0);
  return std::pow(std::min(1.0, e.second / e.first / spread), kShapeExponent * coarse);
}

namespace {

// The range sigma on a coarse curved mesh, the torus and bunny of the corpus: a shape bent by
// ten to twenty degrees between most neighbouring faces, without creases. There a range sigma
// made for noise on flat parts (0.35, a 20 degree difference) takes the shape's own bends for
// features; the filter sharpens them into facets, the more the higher the noise (the corpus
// torus at sigma 0.5: Ea 14.3 deg, against 7.4 with the wider sigma; taubin 4.4). Two
// measurements on Taubin-smoothed copies of the input say a mesh is one:
//  - after 20 iterations (noise gone, smooth bends kept), the 75th percentile of the dihedral
//    angles: 20-21 deg on the torus, 12-13 on the bunny at every noise level, at most 7.1 on
//    the CAD shapes of the corpus and the bench (their creases are few edges);
//  - after 2 iterations (creases not yet rounded off), the share of edges bent by over 40
//    degrees, creases, which a wide sigma would blur where they are many: on a coarse CAD mesh
//    the first reads high from creases rounded by the smoothing (a 258-vertex octahedron: 17
//    deg), and this one reads 10-13 % (a cube of 8 x 8 per side 8 %; a 48-sided cylinder of
//    7.6:1 triangles 13-18 %); the bunny 3-5 %, the corpus torus at most 3 %.
constexpr double kCurvedBendFrom = 8.0, kCurvedBendTo = 12.0;     // degrees, 75th percentile
constexpr double kCreaseAngle = 40.0;                             // degrees
constexpr double kCreaseShareFrom = 0.05, kCreaseShareTo = 0.08;  // of the edges
constexpr int kCreaseIterations = 2, kBendIterations = 20;        // Taubin's lambda|mu pairs

// A smooth shape, finer than a coarse curved one but flat nowhere (the bench's bunny subdivided
// once: its 75th percentile 6.3 deg, below kCurvedBendFrom, but only 30 % of its edges flat,
// bent by kFlatAngle or less after the 20 iterations) and without creases (0.3 % of the edges
// over kCreaseAngle after 2). The CAD shapes of the corpus and the bench keep 39-76 % of their
// edges flat at every noise level, the corpus sphere 15-38 %; every one of them with 39-47 %
// has 2.8 % creases or more, and the folded sheets, which have 0.4-2.4 %, are 66-76 % flat.
// There too the narrow sigma takes tight bends for features (an ear bent 30-70 degrees between
// faces) and sharpens them: crease error 5.00 -> 15.59 deg at sigma 0.05 (9.00 -> 23.41 at 0.1).
constexpr double kFlatAngle = 2.0;                                            // degrees
constexpr double kFlatShareFrom = 0.34, kFlatShareTo = 0.42;                  // of the edges
constexpr double kSmoothCreaseShareFrom = 0.01, kSmoothCreaseShareTo = 0.02;  // of the edges

// Taubin's low-pass (the rounds of coarse curved meshes) rounds a crease a little in every pair,
// where the bilateral filter keeps it: a capped cylinder of 48 x 8 at sigma 0.05-0.1 (coarse share
// 0.07-0.09, 7.4 % of its edges creases, the caps' rims) came out at crease error 6.1-6.9 deg with
// 9 % of each round Taubin's, 0.4-0.6 with none. So the low-pass's share falls off sooner, at
// kLowpassCreaseShareTo: the bunny's creases are 2.8-3.2 % of its edges at sigma 0.1-0.3 (4.75 %
// at 0.5), the corpus torus's at most 3 %, the bumpy spheres' at most 0.13 %.
constexpr double kLowpassCreaseShareTo = 0.06;  // of the edges

// The white share of the stop keeps bends that the rounds flatten where the noise cannot explain
// them: those of edges bent over kSharpAngle after the two pairs, the crease error's edges. A shape
// without them loses to its first round's correlated removal a gentle bend, which costs less
// normal error than the noise the whole target takes away: a sphere of 2,048 triangles with wide
// bumps at 0.05 (no such edge) ended at Ea 1.96 deg with the share, 1.3 without. The subdivided
// bunny has 0.65-0.69 % of its edges so bent, the sphere with six tight bumps 2.2-2.3 %, the bumpy
// sphere of 512 triangles 0.5-0.7 %, the wide bumps and the 48 x 24 torus none.
constexpr double kSharpAngle = 30.0;                              // degrees
constexpr double kSharpShareFrom = 0.001, kSharpShareTo = 0.004;  // of the edges

// A coarse curved mesh's edges bent by over kCreaseAngle are a few scattered ones (the bunny's
// ears and folds), while a CAD mesh's run in lines: a capped cylinder of 24 around and 12 rings
// has as few of them as the bunny (5.1 % of its edges against 2.9-4.8 %), and rims bent by 90
// degrees, which Taubin's low-pass rounds off (crease error 10.6 -> 52.5 deg at sigma 0.1). So the
// shares of a coarse curved mesh also fall with the edges bent by over kLineAngle after the two
// pairs whose two ends each meet another such edge: at most 0.29 % of the edges on the corpus
// bunny and torus at every noise level, 1.4-5.1 % on capped cylinders of 24-32 around with 12-32
// rings, none on the bumpy spheres.
constexpr double kLineAngle = 70.0;                             // degrees
constexpr double kLineShareFrom = 0.004, kLineShareTo = 0.008;  // of the edges

// 1 at or below `from`, 0 at or above `to`, linear between.
double falling(double x, double from, double to) { return std::clamp((to - x) / (to - from), 0.0, 1.0); }

// The angles (degrees) between the two faces of each interior edge, at `positions`; with `ends`,
// also the edge's two vertices, in the same order.
std::vector<double> dihedral_angles(const TriMesh& mesh, const Adjacency& adj,
                                    const std::vector<Vec3>& positions,
                                    std::vector<std::array<uint32_t, 2>>* ends = nullptr) {
  const auto normal = [&](uint32_t f) {
    const Triangle& t = mesh.triangles[f];
    return (positions[t[1]] - positions[t[0]]).cross(positions[t[2]] - positions[t[0]]).normalized();
  };
  std::vector<double> angles;
  for_each_interior_edge(mesh, adj, [&](uint32_t v0, uint32_t v1, uint32_t f0, uint32_t f1) {
    angles.push_back(std::acos(std::clamp(normal(f0).dot(normal(f1)), -1.0, 1.0)) * 180.0 / M_PI);
    if (ends) ends->push_back({v0, v1});
  });
  return angles;
}

// The share of the edges bent by over kLineAngle whose two ends each meet another such edge.
double crease_line_share(std::size_t vertex_count, const std::vector<double>& angles,
                         const std::vector<std::array<uint32_t, 2>>& ends) {
  std::vector<uint32_t> bent_edges(vertex_count, 0);  // per vertex
  for (std::size_t e = 0; e < angles.size(); ++e)
    if (angles[e] > kLineAngle) {
      ++bent_edges[ends[e][0]];
      ++bent_edges[ends[e][1]];
    }
  std::size_t in_lines = 0;
  for (std::size_t e = 0; e < angles.size(); ++e)
    in_lines += angles[e] > kLineAngle && bent_edges[ends[e][0]] >= 2 && bent_edges[ends[e][1]] >= 2;
  return static_cast<double>(in_lines) / static_cast<double>(angles.size());
}

}  // namespace

CurvedShares curved_shares(const TriMesh& input, const Adjacency& adj, const RunControl& control,
                           bool crease_lines) {
  std::vector<Vec3> smoothed = input.positions;
  TaubinOptions taubin;
  taubin.iterations = kCreaseIterations;
  if (!taubin_smooth(smoothed, adj, taubin, control).ok()) return {};
  std::vector<std::array<uint32_t, 2>> ends;
  const std::vector<double> lightly = dihedral_angles(input, adj, smoothed, &ends);
  if (lightly.empty()) return {};
  const double no_lines = crease_lines ? falling(crease_line_share(input.vertex_count(), lightly, ends),
                                                 kLineShareFrom, kLineShareTo)
                                       : 1.0;
  const double creases = static_cast<double>(
      std::count_if(lightly.begin(), lightly.end(), [](double a) { return a > kCreaseAngle; }));
  const double sharp = static_cast<double>(
      std::count_if(lightly.begin(), lightly.end(), [](double a) { return a > kSharpAngle; }));
  taubin.iterations = kBendIterations - kCreaseIterations;
  if (!taubin_smooth(smoothed, adj, taubin, control).ok()) return {};
  std::vector<double> angles = dihedral_angles(input, adj, smoothed);
  const auto p75 = angles.begin() + static_cast<std::ptrdiff_t>(angles.size() * 3 / 4);
  std::nth_element(angles.begin(), p75, angles.end());
  const double bent = std::clamp((*p75 - kCurvedBendFrom) / (kCurvedBendTo - kCurvedBendFrom), 0.0, 1.0);
  const double crease_share = creases / static_cast<double>(lightly.size());
  const double flat_share = static_cast<double>(std::count_if(angles.begin(), angles.end(),
                                                              [](double a) { return a <= kFlatAngle; })) /
                            static_cast<double>(angles.size());
  const double uncreased = no_lines * falling(crease_share, kCreaseShareFrom, kCreaseShareTo);
  return {bent * uncreased,
          falling(flat_share, kFlatShareFrom, kFlatShareTo) *
              falling(crease_share, kSmoothCreaseShareFrom, kSmoothCreaseShareTo),
          bent * no_lines * falling(crease_share, kCreaseShareFrom, kLowpassCreaseShareTo),
          1.0 - falling(sharp / static_cast<double>(lightly.size()), kSharpShareFrom, kSharpShareTo),
          uncreased};
}

double curved_share(const TriMesh& input, const Adjacency& adj, bool smooth_shapes,
                    const RunControl& control) {
  return widening_share(curved_shares(input, adj, control), smooth_shapes);
}

}  // namespace adaptive
}  // namespace md
