#include "denoise/adaptive_bends.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "denoise/adaptive_regime.h"
#include "mesh/interior_edges.h"
#include "util/parallel.h"

namespace md {
namespace adaptive {

namespace {

// Above this noise over the face spacing (radians) the input's bends are no evidence: a crease
// the noise broke comes back by more than the seed threshold below (the bench's box of 4:1
// triangles at 0.2 reads 0.16, its graded cube at 0.3 0.27; with the return there their mean Ea
// over 20 draws went from 1.18 to 3.10 and 5.14 deg).
constexpr double kNoiseCeiling = 0.15;
// A bend that grew by more than kSeedGrowth x the bend noise starts a region; an edge beside a
// face of a region joins it when its bend grew by more than kSpreadGrowth x. On the subdivided
// bunny at 0.05 the seeds alone left the crease error at 6.41 deg (the wedge moves to the next
// ring of edges); spreading at 1.0 x takes noise back on smooth curved meshes (README, step 9).
constexpr double kSeedGrowth = 4.0;
constexpr double kSpreadGrowth = 1.5;
constexpr int kRounds = 8;  // rounds of spreading: a region reaches 8 rings of edges past a seed
// A face of the input agrees with a neighbour whose normal is within kAgreeWithin x the noise
// over the face spacing of its own (chord length). A seed needs a face with fewer than
// kAgreeingNeighbours such neighbours in its ring, where at least kDisagreeingShare of the ring
// is alike: a tip. One face that the noise turned on a crease (the corpus cube at 0.1 has one, at
// 56 deg where the clean bend is 90) disagrees with its ring, but its ring agrees, and taking its
// normal back put a spike there (Hd_sym 2.83 -> 5.77e-3).
constexpr double kAgreeWithin = 3.0;
constexpr int kAgreeingNeighbours = 5;
constexpr double kDisagreeingShare = 0.4;

double bend(const Vec3& a, const Vec3& b) { return std::acos(std::clamp(a.dot(b), -1.0, 1.0)); }

std::vector<Vec3> unit_normals(const std::vector<Vec3>& positions, const std::vector<Triangle>& triangles,
                               int threads) {
  std::vector<Vec3> normals(triangles.size());
  parallel_for(triangles.size(), threads, [&](std::size_t f) {
    const Triangle& t = triangles[f];
    const Vec3 n = (positions[t[1]] - positions[t[0]]).cross(positions[t[2]] - positions[t[0]]);
    const double length = n.norm();
    normals[f] = length > 0.0 ? Vec3(n / length) : Vec3::Zero();
  });
  return normals;
}

// Per face: 1 where it could seed a region (above).
std::vector<uint8_t> tip_faces(const FaceRing& ring, const std::vector<Vec3>& normals, double within,
                               int threads) {
  const std::size_t count = normals.size();
  std::vector<uint8_t> alone(count), tip(count);
  parallel_for(count, threads, [&](std::size_t f) {
    int agreeing = 0;
    for (uint32_t s = ring.offsets[f]; s < ring.offsets[f + 1]; ++s)
      agreeing += (normals[f] - normals[ring.faces[s]]).norm() < within;
    alone[f] = agreeing < kAgreeingNeighbours;
  });
  parallel_for(count, threads, [&](std::size_t f) {
    const uint32_t b = ring.offsets[f], e = ring.offsets[f + 1];
    int alike = 0;
    for (uint32_t s = b; s < e; ++s) alike += alone[ring.faces[s]];
    tip[f] = alone[f] && alike >= kDisagreeingShare * static_cast<double>(e - b);
  });
  return tip;
}

}  // namespace

std::size_t return_grown_bends(const BendReturnInput& in, const Adjacency& adj, int threads, FaceGeometry& g,
                               VertexUpdateBuffers& buffers, TriMesh& mesh) {
  const double noise_angle = in.noise / in.unit;
  if (!(noise_angle < kNoiseCeiling)) return 0;
  const FaceRing& ring = *in.ring;
  const std::vector<Vec3> input = unit_normals(*in.from, mesh.triangles, threads);
  std::vector<std::array<uint32_t, 2>> edges;
  for_each_interior_edge(mesh, adj, [&](uint32_t, uint32_t, uint32_t f0, uint32_t f1) {
    if (input[f0].squaredNorm() > 0.0 && input[f1].squaredNorm() > 0.0) edges.push_back({f0, f1});
  });
  const std::size_t face_count = input.size();
  std::vector<double> growth(edges.size());
  std::vector<uint8_t> taken(face_count, 0), beside(face_count), tips;
  std::vector<Vec3> targets;
  double bend_noise = noise_angle;
  for (int round = 0; round < kRounds; ++round) {
    compute_face_geometry(mesh, threads, g);
    parallel_for(edges.size(), threads, [&](std::size_t e) {
      const auto [f0, f1] = edges[e];
      const bool degenerate = g.normals[f0].squaredNorm() == 0.0 || g.normals[f1].squaredNorm() == 0.0;
      growth[e] = degenerate ? 0.0 : bend(g.normals[f0], g.normals[f1]) - bend(input[f0], input[f1]);
    });
    if (round == 0) {
      // On a smooth curved mesh the bends change by more than the noise over the face spacing
      // says (the torus of 48 x 24 at 0.05: a robust spread of 0.059 against 0.043), so the
      // larger of the two is the bend noise.
      std::vector<double> spread = growth;
      const double middle = median_of(spread);
      for (double& x : spread) x = std::abs(x - middle);
      bend_noise = std::max(noise_angle, 1.4826 * median_of(spread));
      if (std::none_of(growth.begin(), growth.end(), [&](double x) { return x > kSeedGrowth * bend_noise; }))
        return 0;
      tips = tip_faces(ring, input, kAgreeWithin * noise_angle, threads);
    }
    parallel_for(face_count, threads, [&](std::size_t f) {
      uint8_t next_to_taken = taken[f];
      for (uint32_t s = ring.offsets[f]; s < ring.offsets[f + 1] && !next_to_taken; ++s)
        next_to_taken = taken[ring.faces[s]];
      beside[f] = next_to_taken;
    });
    std::size_t joined = 0;  // serial: each edge writes two faces
    for (std::size_t e = 0; e < edges.size(); ++e) {
      const auto [f0, f1] = edges[e];
      const bool spreading = beside[f0] || beside[f1];
      const bool grew = growth[e] > (spreading ? kSpreadGrowth : kSeedGrowth) * bend_noise;
      if (!grew || !(spreading || tips[f0] || tips[f1]) || (taken[f0] && taken[f1])) continue;
      taken[f0] = taken[f1] = 1;
      ++joined;
    }
    if (joined == 0) break;
    targets = g.normals;
    for (std::size_t f = 0; f < face_count; ++f)
      if (taken[f]) targets[f] = input[f];
    for (int p = 0; p < in.vertex_passes; ++p)
      vertex_update_from_normals(mesh, adj, adj.fixed, targets, threads, buffers);
  }
  return static_cast<std::size_t>(std::count(taken.begin(), taken.end(), uint8_t{1}));
}

}  // namespace adaptive
}  // namespace md
