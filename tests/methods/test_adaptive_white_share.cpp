// The adaptive method's white share of its discrepancy target (denoise/adaptive_stop.h): the
// correlation of a first round's removal with its ring's tells noise taken away from shape.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "denoise/adaptive.h"
#include "denoise/adaptive_regime.h"
#include "denoise/adaptive_stop.h"
#include "eval/metrics.h"
#include "helpers.h"
#include "mesh/adjacency.h"
#include "mesh/shapes.h"
#include "methods/adaptive_test_helpers.h"

namespace md {
namespace {

// The positions of `mesh` with each vertex moved by removed[v] against its unit radial normal
// (the meshes here are spheres about the origin).
std::vector<Vec3> removed_along_normals(const TriMesh& mesh, const std::vector<double>& removed,
                                        std::vector<Vec3>& normals) {
  normals.resize(mesh.vertex_count());
  std::vector<Vec3> to = mesh.positions;
  for (std::size_t v = 0; v < to.size(); ++v) {
    normals[v] = mesh.positions[v].normalized();
    to[v] -= removed[v] * normals[v];
  }
  return to;
}

// White noise removed: no correlation with the ring; noise less its ring average (what a first
// smoothing step takes): negative; a removal smooth over the surface (a bend taken away): close
// to 1. The high-passed noise keeps the whole target and the smooth removal none. All the noise
// removed at once keeps most of it (a first round takes less: -0.12 to -0.30 on the bench).
TEST(AdaptiveStop, RemovalCorrelationTellsNoiseFromShape) {
  TriMesh sphere = shapes::subdivided_octahedron(5);
  for (Vec3& p : sphere.positions) p.normalize();
  const Adjacency adj = build_adjacency(sphere);
  std::mt19937 rng(5);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::vector<double> white(sphere.vertex_count()), high_pass(white.size()), smooth(white.size());
  for (double& x : white) x = gauss(rng);
  for (std::size_t v = 0; v < white.size(); ++v) {
    double ring = 0.0;
    for (uint32_t s = adj.neighbor_offsets[v]; s < adj.neighbor_offsets[v + 1]; ++s)
      ring += white[adj.neighbors[s]];
    high_pass[v] =
        white[v] - ring / static_cast<double>(adj.neighbor_offsets[v + 1] - adj.neighbor_offsets[v]);
    smooth[v] = 0.01 * std::sin(3.0 * sphere.positions[v].x()) * std::cos(2.0 * sphere.positions[v].y());
  }
  std::vector<Vec3> normals;
  const auto correlation = [&](const std::vector<double>& removed) {
    const std::vector<Vec3> to = removed_along_normals(sphere, removed, normals);
    return adaptive::removal_correlation(sphere.positions, to, normals, adj);
  };
  const double of_white = correlation(white), of_high_pass = correlation(high_pass),
               of_smooth = correlation(smooth);
  std::printf("correlation: white %.3f, high-passed %.3f, smooth %.3f\n", of_white, of_high_pass, of_smooth);
  EXPECT_LT(std::abs(of_white), 0.05);
  EXPECT_LT(of_high_pass, -0.15);
  EXPECT_GT(of_smooth, 0.9);
  EXPECT_GT(adaptive::white_share_of_target(of_white, 1.0), 0.8);
  EXPECT_EQ(adaptive::white_share_of_target(of_high_pass, 1.0), 1.0);
  EXPECT_EQ(adaptive::white_share_of_target(of_smooth, 1.0), 0.0);
  const double halfway = adaptive::white_share_of_target(0.3, 1.0);
  EXPECT_GT(halfway, 0.0);
  EXPECT_LT(halfway, 1.0);
  // Without sharp bends nothing shrinks; half of them, half of the shrinking.
  EXPECT_EQ(adaptive::white_share_of_target(of_smooth, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(adaptive::white_share_of_target(of_smooth, 0.5), 0.5);
}

// The sphere with six tight bumps (2,048 triangles, each bump a grid step wide) at sigma 0.1:
// its first round sinks the tips, a removal that agrees with its ring's (correlation 0.3), and a
// whole target would sink them further, rounding the bumps' edges (48 over 30 degrees). With the
// target shrunk the bumps' dihedral angles and the surface end closer to the clean ones than the
// input's and than without the share (the price: less noise taken off the sphere, Ea about 4.1
// degrees where the whole target gives 2.5, the input 5.7).
TEST(Adaptive, WhiteShareKeepsTheTightBumpsTheRoundsWouldSink) {
  const TriMesh clean = shapes::bumped_sphere(4, 0.3, 0.1);
  for (uint32_t seed : {11u, 12u, 13u}) {
    const TriMesh noisy = test::add_noise(clean, 0.1, seed);
    const test::WithAndWithout runs = test::run_with_and_without(noisy, &AdaptiveOptions::use_white_share);
    ASSERT_FALSE(HasFailure());
    const QualityFigures in = evaluate_quality(noisy, clean), with = evaluate_quality(runs.with, clean),
                         without = evaluate_quality(runs.without, clean);
    std::printf(
        "seed %u: crease error %.2f deg with the share, %.2f without, input %.2f; Hd_sym %.2f / %.2f / %.2f e-3\n",
        seed, with.crease_mae_deg, without.crease_mae_deg, in.crease_mae_deg, with.hd_sym * 1e3,
        without.hd_sym * 1e3, in.hd_sym * 1e3);
    EXPECT_LT(with.crease_mae_deg, in.crease_mae_deg) << "seed " << seed;
    EXPECT_LT(with.crease_mae_deg, without.crease_mae_deg) << "seed " << seed;
    EXPECT_LT(with.hd_sym, in.hd_sym) << "seed " << seed;
    EXPECT_LT(with.ea_deg, in.ea_deg) << "seed " << seed;
  }
}

// Where the first round took noise alone (its removal anticorrelates with its ring's, as on
// every CAD shape and coarse mesh of the corpus and the bench), the share is 1 and the output is
// the same to the bit.
TEST(Adaptive, WhiteShareLeavesRoundsThatTookNoiseAlone) {
  const std::pair<TriMesh, double> cases[] = {{test::grid_cube(16), 0.1},
                                              {shapes::torus(1.0, 0.4, 48, 24), 0.05},
                                              {shapes::folded_sheet(24, 90.0), 0.2}};
  for (const auto& [clean, sigma] : cases) {
    const TriMesh noisy = test::add_noise(clean, sigma, 21);
    const test::WithAndWithout runs = test::run_with_and_without(noisy, &AdaptiveOptions::use_white_share);
    ASSERT_FALSE(HasFailure());
    EXPECT_EQ(runs.with.positions, runs.without.positions) << clean.triangles.size() << " triangles";
  }
}

// A shape without sharp bends (the sphere with six wide bumps, 0.15 of its radius high and wide:
// no edge bent over 30 degrees) loses to its first round's correlated removal (0.30 at sigma 0.05)
// a gentle bend, which costs less normal error than the noise the whole target takes away: the
// share stands down there (Ea 1.2-1.3 deg, 1.9-2.0 with it), and stands on the tight bumps.
TEST(Adaptive, WhiteShareLeavesShapesWithoutSharpBends) {
  const TriMesh wide = shapes::bumped_sphere(4, 0.15, 0.15), tight = shapes::bumped_sphere(4, 0.3, 0.1);
  for (uint32_t seed : {1u, 2u, 3u}) {
    const TriMesh noisy_wide = test::add_noise(wide, 0.05, seed),
                  noisy_tight = test::add_noise(tight, 0.05, seed);
    EXPECT_EQ(adaptive::curved_shares(noisy_wide, build_adjacency(noisy_wide), {}).sharp, 0.0)
        << "seed " << seed;
    EXPECT_EQ(adaptive::curved_shares(noisy_tight, build_adjacency(noisy_tight), {}).sharp, 1.0)
        << "seed " << seed;
    const test::WithAndWithout runs =
        test::run_with_and_without(noisy_wide, &AdaptiveOptions::use_white_share);
    ASSERT_FALSE(HasFailure());
    EXPECT_EQ(runs.with.positions, runs.without.positions) << "seed " << seed;
    EXPECT_LT(mean_normal_error_deg(runs.with, wide), 0.5 * mean_normal_error_deg(noisy_wide, wide))
        << "seed " << seed;
  }
}

}  // namespace
}  // namespace md
