// The adaptive method's parts, each against a figure it must reach: the noise estimate against
// known noise, the discrepancy stop, the spike pass on impulse noise, the volume restoration,
// and a clean mesh left where it is.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>
#include <utility>

#include "denoise/adaptive.h"
#include "denoise/adaptive_regime.h"
#include "denoise/face_ops.h"
#include "eval/metrics.h"
#include "helpers.h"
#include "mesh/adjacency.h"
#include "mesh/shapes.h"
#include "methods/adaptive_test_helpers.h"

namespace md {
namespace {

using test::normal_part_of_noise;
using test::rms_distance;
using test::run_with_and_without;
using test::WithAndWithout;

// The estimate reads low by 5-20 %: the noisy normals lean with the noise and absorb part of
// it (more at higher noise). The discrepancy factor is chosen on top of that (README).
TEST(Adaptive, NoiseEstimateFindsTheNormalPartOfKnownNoiseOnFlatAndCurvedShapes) {
  const TriMesh shapes[] = {test::grid_cube(20), test::subdivided_octahedron(5),
                            test::torus(1.0, 0.4, 96, 48)};
  for (const TriMesh& clean : shapes) {
    for (double sigma : {0.1, 0.3}) {
      const TriMesh noisy = test::add_noise(clean, sigma, 31);
      const double ratio =
          estimate_normal_noise(noisy, build_adjacency(noisy)) / normal_part_of_noise(clean, sigma);
      std::printf("sigma %.1f: estimate / truth %.3f\n", sigma, ratio);
      EXPECT_GT(ratio, 0.75);
      EXPECT_LT(ratio, 1.05);
    }
  }
}

TEST(Adaptive, SecondDifferenceKeepsCurvatureOutOfTheNoiseEstimateOnACoarseShape) {
  const TriMesh clean = test::torus(1.0, 0.5, 16, 8);  // 22.5 and 45 degrees between rings
  const TriMesh noisy = test::add_noise(clean, 0.05, 36);
  const Adjacency adj = build_adjacency(noisy);
  const double truth = normal_part_of_noise(clean, 0.05);
  const double both = estimate_normal_noise(noisy, adj) / truth,
               first = estimate_normal_noise(noisy, adj, {false, false}) / truth;
  std::printf("coarse torus: estimate / truth %.2f, first difference alone %.2f\n", both, first);
  EXPECT_LT(both, 0.5 * first);
  EXPECT_LT(both, 2.0);
}

// The face pairs' statistic is exact to first order: on a flat sheet with noise along the normal
// it reads the noise (low by the saturation of the normals, 0.5-3 % at 0.1).
TEST(Adaptive, FacePairsReadTheNoiseOfAFlatSheet) {
  const TriMesh clean = shapes::folded_sheet(32, 0);
  for (uint32_t seed : {61u, 62u}) {
    const TriMesh noisy = shapes::add_normal_noise(clean, 0.1, seed);
    const FilterSetup setup = prepare_filter(noisy, 1);
    const double ratio = adaptive::noise_estimates(noisy, setup.adj, setup.geometry, 1).pairs.sigma /
                         (0.1 * mean_edge_length(clean));
    std::printf("flat sheet, seed %u: face pairs / truth %.3f\n", seed, ratio);
    EXPECT_GT(ratio, 0.9);
    EXPECT_LT(ratio, 1.05);
  }
}

// Above 262,144 edges the face pairs are those of every stride-th vertex (here every 3rd, of a
// 529,200-triangle cube): the same figure on any thread count, and still the noise.
TEST(Adaptive, FacePairsSampleALargeMeshAlikeOnAnyThreadCount) {
  const TriMesh clean = test::grid_cube(210);
  const TriMesh noisy = shapes::add_normal_noise(clean, 0.1, 63);
  const FilterSetup setup = prepare_filter(noisy, 2);
  const adaptive::FacePairNoise one = adaptive::noise_estimates(noisy, setup.adj, setup.geometry, 1).pairs,
                                two = adaptive::noise_estimates(noisy, setup.adj, setup.geometry, 2).pairs;
  const double ratio = one.sigma / (0.1 * mean_edge_length(clean));
  std::printf("529k-triangle cube: face pairs / truth %.4f\n", ratio);
  EXPECT_EQ(one.sigma, two.sigma);
  EXPECT_EQ(one.turn, two.turn);
  EXPECT_GT(ratio, 0.9);
  EXPECT_LT(ratio, 1.05);
}

// Where most vertices sit on a crease, both vertex estimates read high: a star prism's sides one
// or two faces wide put every vertex or two in three on one (6.6x and 3.5x the noise). The face
// pairs read 1.65x and 1.36x (their creases, a third and a sixth of the edges, shift the median),
// and the estimate is capped at 1.5x theirs; elsewhere they change no estimate.
TEST(Adaptive, NoiseEstimateHoldsWhereMostVerticesSitOnCreases) {
  for (int per_side : {1, 2}) {
    const TriMesh clean = shapes::star_prism(12, per_side, 8, 0.7);
    const TriMesh noisy = test::add_noise(clean, 0.1, 800);
    const Adjacency adj = build_adjacency(noisy);
    const double truth = normal_part_of_noise(clean, 0.1),
                 estimate = estimate_normal_noise(noisy, adj) / truth,
                 vertices = estimate_normal_noise(noisy, adj, {true, false}) / truth;
    std::printf("star, sides of %d: estimate / truth %.2f, vertex estimates alone %.2f\n", per_side, estimate,
                vertices);
    EXPECT_GT(vertices, 3.0);
    EXPECT_GT(estimate, 0.8);
    EXPECT_LT(estimate, 0.75 * vertices);
    EXPECT_LT(estimate, 2.6);
  }
  const TriMesh others[] = {test::grid_cube(20), test::subdivided_octahedron(5),
                            test::torus(1.0, 0.4, 96, 48), test::torus(1.0, 0.5, 16, 8)};
  for (const TriMesh& clean : others) {
    const TriMesh noisy = test::add_noise(clean, 0.1, 31);
    const Adjacency adj = build_adjacency(noisy);
    EXPECT_EQ(estimate_normal_noise(noisy, adj), estimate_normal_noise(noisy, adj, {true, false}));
  }
}

// With the vertex estimates alone, a star prism with sides of one face read 6.6x its noise at 0.1:
// the range cutoff let its tips through, the stop came late, and the rounds rounded them (crease
// error above the input's on two of these three draws).
TEST(Adaptive, KeepsTheTipsOfAStarPrism) {
  const TriMesh clean = shapes::star_prism(12, 1, 8, 0.7);
  int worse_without = 0;
  for (uint32_t seed : {800u, 801u, 802u}) {
    const test::QualityWithAndWithout q = test::quality_with_and_without(
        clean, test::add_noise(clean, 0.1, seed), &AdaptiveOptions::use_face_pair_noise);
    std::printf("star, seed %u: crease %.2f in, %.2f out (%.2f without), Hd_sym %.2f in, %.2f out (1e-3)\n",
                seed, q.input.crease_mae_deg, q.with.crease_mae_deg, q.without.crease_mae_deg,
                1e3 * q.input.hd_sym, 1e3 * q.with.hd_sym);
    EXPECT_LT(q.with.ea_deg, q.input.ea_deg) << seed;
    EXPECT_LT(q.with.ev, q.input.ev) << seed;
    EXPECT_LT(q.with.crease_mae_deg, q.input.crease_mae_deg) << seed;
    EXPECT_LT(q.with.hd_sym, q.input.hd_sym) << seed;
    worse_without += q.without.crease_mae_deg > q.input.crease_mae_deg;
  }
  EXPECT_GE(worse_without, 2);
}

TEST(Adaptive, StopsWhenTheMeshHasMovedByTheDiscrepancyTimesTheNoise) {
  const TriMesh clean = test::torus(1.0, 0.4, 96, 48);
  const TriMesh noisy = test::add_noise(clean, 0.2, 32);
  AdaptiveOptions o;
  o.use_volume_correction = false;  // so that the movement is the iterations' own
  o.use_spike_removal = false;
  o.use_residual_restore = false;
  o.use_fold_repair = false;
  auto r = denoise_adaptive(noisy, o, {});
  ASSERT_TRUE(r.ok());
  ASSERT_LT(r.value().iterations_run, o.max_outer_iterations);
  const double target = o.discrepancy * estimate_normal_noise(noisy, build_adjacency(noisy));
  EXPECT_NEAR(rms_distance(r.value().mesh, noisy) / target, 1.0, 1e-6);
  const QualityFigures before = evaluate_quality(noisy, clean),
                       after = evaluate_quality(r.value().mesh, clean);
  EXPECT_LT(after.ea_deg, 0.25 * before.ea_deg);
}

// A 24 x 12 torus (15 and 30 degrees between rings) at noise 0.15: the two noise estimates differ
// by a fifth there, and the stop made for noise alone leaves Ev and the crease error above the
// input's; the shorter stop leaves every figure below it. (With the wider range sigma of coarse
// curved meshes, which this torus also gets, both runs end below the input, and so they do with
// the rounds of Taubin's low-pass, which keep its bends: the stop is measured here on the
// bilateral filter's rounds with the narrow sigma.)
TEST(Adaptive, StopsSoonerOnACoarseCurvedMeshWhoseRoughnessIsPartlyShape) {
  const TriMesh clean = test::torus(1.0, 0.4, 24, 12);
  const TriMesh noisy = test::add_noise(clean, 0.15, 52);
  AdaptiveOptions narrow_range;
  narrow_range.use_curved_range = false;
  narrow_range.use_curved_lowpass = false;
  const WithAndWithout runs = run_with_and_without(noisy, &AdaptiveOptions::use_shape_share, narrow_range);
  const QualityFigures input = evaluate_quality(noisy, clean), with = evaluate_quality(runs.with, clean),
                       without = evaluate_quality(runs.without, clean);
  std::printf("Ev 1e-3 / crease deg: input %.3f / %.2f, with %.3f / %.2f, without %.3f / %.2f\n",
              input.ev * 1e3, input.crease_mae_deg, with.ev * 1e3, with.crease_mae_deg, without.ev * 1e3,
              without.crease_mae_deg);
  EXPECT_GT(without.ev, input.ev);
  EXPECT_GT(without.crease_mae_deg, input.crease_mae_deg);
  EXPECT_LT(with.ea_deg, 0.9 * input.ea_deg);
  EXPECT_LT(with.ev, 0.9 * input.ev);
  EXPECT_LT(with.crease_mae_deg, input.crease_mae_deg);
  EXPECT_LT(with.hd_sym, input.hd_sym);
}

// Where the two estimates agree to within their spread (CAD shapes, a finely tessellated torus),
// the stop is the plain one: the output is bit for bit the same with and without the share. On a
// small mesh that spread is wide: the two differ by 12 % on a 258-vertex octahedron at noise 0.15
// by chance; a first version, which took every ratio below 0.95 for shape, stopped it at Ea 1.13
// deg instead of 0.44. And where the estimates differ because a finely tessellated shape bends
// smoothly (a 48 x 24 torus at noise 0.05: the second is 0.58 of the first), the filter removes
// noise, not shape: without the bend's measure the shorter stop left it at Ea 3.38 deg, not 0.71.
TEST(Adaptive, KeepsTheWholeDiscrepancyTargetWhereTheRoughnessIsNoise) {
  const TriMesh shapes[] = {test::grid_cube(12), test::subdivided_octahedron(4),
                            test::torus(1.0, 0.4, 64, 32)};
  for (const TriMesh& clean : shapes) {
    for (double sigma : {0.1, 0.3}) {
      const WithAndWithout runs =
          run_with_and_without(test::add_noise(clean, sigma, 53), &AdaptiveOptions::use_shape_share);
      EXPECT_EQ(runs.with.positions, runs.without.positions) << "sigma " << sigma;
    }
  }
  const TriMesh small = test::add_noise(test::subdivided_octahedron(3), 0.15, 51);
  const Adjacency adj = build_adjacency(small);
  EXPECT_LT(estimate_normal_noise(small, adj), 0.9 * estimate_normal_noise(small, adj, {false, false}));
  const WithAndWithout runs = run_with_and_without(small, &AdaptiveOptions::use_shape_share);
  EXPECT_EQ(runs.with.positions, runs.without.positions) << "258-vertex octahedron";
  const TriMesh smooth = test::add_noise(test::torus(1.0, 0.4, 48, 24), 0.05, 52);
  const Adjacency smooth_adj = build_adjacency(smooth);
  EXPECT_LT(estimate_normal_noise(smooth, smooth_adj),
            0.7 * estimate_normal_noise(smooth, smooth_adj, {false, false}));
  const WithAndWithout smooth_runs = run_with_and_without(smooth, &AdaptiveOptions::use_shape_share);
  EXPECT_EQ(smooth_runs.with.positions, smooth_runs.without.positions) << "48 x 24 torus at noise 0.05";
}

// A mesh whose creases inflate its first difference: a 512-triangle octahedron at 0.2 (seeds 2
// and 3) reads shape shares of 0.35 and 0.38, and a target shrunk by them stops at Ea 4.59 / 4.39
// deg (input 10.62 / 11.13), crease error 5.75 / 6.51. It reads creased, so the share stands down:
// the output is the one without it, bit for bit, at Ea 0.36 / 0.69 and crease error 0.42 / 0.71.
TEST(Adaptive, TheShapeShareStandsDownOnACreasedMesh) {
  const TriMesh clean = test::subdivided_octahedron(3);
  for (uint32_t seed : {2u, 3u}) {
    const TriMesh noisy = test::add_noise(clean, 0.2, seed);
    const FilterSetup setup = prepare_filter(noisy, 1);
    const double share = adaptive::shape_share_of_target(
        adaptive::noise_estimates(noisy, setup.adj, setup.geometry, 1), setup.unit);
    EXPECT_LT(share, 0.5) << "seed " << seed;
    EXPECT_EQ(adaptive::curved_shares(noisy, setup.adj, {}).uncreased, 0.0) << "seed " << seed;
    const WithAndWithout runs = run_with_and_without(noisy, &AdaptiveOptions::use_shape_share);
    EXPECT_EQ(runs.with.positions, runs.without.positions) << "seed " << seed;
    AdaptiveOptions shrunk;
    shrunk.use_shape_share = false;
    shrunk.discrepancy *= share;
    auto shrunk_run = denoise_adaptive(noisy, shrunk, {});
    ASSERT_TRUE(shrunk_run.ok()) << shrunk_run.status().message();
    const QualityFigures input = evaluate_quality(noisy, clean), with = evaluate_quality(runs.with, clean),
                         shrunk_stop = evaluate_quality(shrunk_run.value().mesh, clean);
    EXPECT_GT(shrunk_stop.ea_deg, 4.0 * with.ea_deg) << "seed " << seed;
    EXPECT_LT(with.ea_deg, 0.1 * input.ea_deg) << "seed " << seed;
    EXPECT_LT(with.crease_mae_deg, 0.1 * input.crease_mae_deg) << "seed " << seed;
    EXPECT_LT(with.hd_sym, input.hd_sym) << "seed " << seed;
    EXPECT_LT(with.ev, input.ev) << "seed " << seed;
  }
}

// The longest run of rounds whose step is over 1.2 x the smallest step before it.
int longest_rise(const std::vector<double>& steps) {
  int longest = 0, run = 0;
  double smallest = steps.empty() ? 0.0 : steps.front();
  for (double step : steps) {
    run = step > 1.2 * smallest ? run + 1 : 0;
    longest = std::max(longest, run);
    smallest = std::min(smallest, step);
  }
  return longest;
}

// Long thin triangles under noise about as large as their short sides: the rounds drift instead
// of converging, their steps growing from some round on, and each such round adds error. The
// method gives back the positions after the smallest step. The bench's 7.6:1 cylinder, with
// seeds of its own (the bench's is 20): without the watch, Ea 9.71 / 9.77 / 15.57 / 8.50 deg
// and Hd_sym 73.1 / 54.7 / 92.1 / 55.9e-3 (the first and third above the noisy input's).
TEST(Adaptive, GivesBackThePositionsOfTheSmallestStepWhenTheRoundsDiverge) {
  const TriMesh clean = shapes::capped_cylinder(48, 4, 4.0);
  for (uint32_t seed : {11u, 19u, 20u, 24u}) {
    const TriMesh noisy = test::add_noise(clean, 0.2, seed);
    // The drift stop also ends such runs (their movement grows steadily): off in both, so that
    // the watch is measured alone.
    AdaptiveOptions watched, running_on;
    watched.use_drift_stop = running_on.use_drift_stop = false;
    running_on.use_divergence_stop = false;
    auto with = denoise_adaptive(noisy, watched, {}), without = denoise_adaptive(noisy, running_on, {});
    ASSERT_TRUE(with.ok() && without.ok());
    EXPECT_GE(longest_rise(without.value().convergence), 5) << "seed " << seed << ": the rounds converge";
    EXPECT_LT(with.value().iterations_run, without.value().iterations_run) << "seed " << seed;
    const QualityFigures input = evaluate_quality(noisy, clean),
                         kept = evaluate_quality(with.value().mesh, clean),
                         drifted = evaluate_quality(without.value().mesh, clean);
    EXPECT_LT(kept.ea_deg, 0.8 * drifted.ea_deg) << "seed " << seed;
    EXPECT_LT(kept.hd_sym, 0.8 * drifted.hd_sym) << "seed " << seed;
    EXPECT_LT(kept.hd_sym, 0.7 * input.hd_sym) << "seed " << seed;
  }
}

// Where the rounds converge, neither watch ends them: a step may still rise for a round or two
// (with this seed, the cube at 0.3 and 0.5 by 1.38 and 1.28 x, the octahedron at 0.5 by 1.83 x,
// each for one round), and the movement levels off however slowly the creases sharpen (the cube,
// the octahedron, the folded sheet and the 7.6:1 cylinder take 40-60 rounds at 0.1).
TEST(Adaptive, LeavesConvergingRunsAsTheyAre) {
  const TriMesh shapes[] = {test::grid_cube(12), test::subdivided_octahedron(4), shapes::folded_sheet(24, 90),
                            shapes::capped_cylinder(48, 4, 4.0)};
  for (const TriMesh& clean : shapes) {
    for (double sigma : {0.1, 0.3, 0.5}) {
      const TriMesh noisy = test::add_noise(clean, sigma, 56);
      for (bool AdaptiveOptions::*watch :
           {&AdaptiveOptions::use_divergence_stop, &AdaptiveOptions::use_drift_stop}) {
        const WithAndWithout runs = run_with_and_without(noisy, watch);
        EXPECT_EQ(runs.with.positions, runs.without.positions)
            << clean.vertex_count() << " vertices, sigma " << sigma
            << (watch == &AdaptiveOptions::use_drift_stop ? ", drift stop" : ", divergence stop");
      }
    }
  }
}

// Where the filter facets narrow curved strips or a cut corner, its rounds move the mesh at a
// steady rate after the noise is gone, and each of them adds error; the drift stop ends them
// there. The bench's cube with a corner cut at 0.2 and its torus with noise and 5 % spikes, with
// seeds of their own: without the stop 22-47 rounds, Ea 1.87-2.28 and 1.44-1.78 deg; with it
// 14-26 rounds, Ea 1.81-2.19 and 0.81-1.25. The fold sides are off here, to see the stop alone:
// with them the cube's seed 64 ends at Ea 2.030 deg with the stop and 2.028 without (Ev 1.17 and
// 1.21e-3).
TEST(Adaptive, StopsWhenTheRoundsDriftAtASteadyRate) {
  const TriMesh cut = shapes::cut_corner_cube(16, 2.0), torus = test::torus(1.0, 0.4, 64, 32);
  for (uint32_t seed : {61u, 62u, 63u, 64u}) {
    const std::pair<const TriMesh*, TriMesh> cases[] = {
        {&cut, test::add_noise(cut, 0.2, seed)},
        {&torus, shapes::add_spikes(test::add_noise(torus, 0.1, seed), 0.05, 1.0, seed + 500)}};
    for (const auto& [clean, noisy] : cases) {
      AdaptiveOptions stopping, running_on;
      stopping.use_fold_sides = running_on.use_fold_sides = false;
      running_on.use_drift_stop = false;
      auto with = denoise_adaptive(noisy, stopping, {}), without = denoise_adaptive(noisy, running_on, {});
      ASSERT_TRUE(with.ok() && without.ok());
      const QualityFigures input = evaluate_quality(noisy, *clean),
                           stopped = evaluate_quality(with.value().mesh, *clean),
                           drifted = evaluate_quality(without.value().mesh, *clean);
      const std::string what =
          std::to_string(clean->vertex_count()) + " vertices, seed " + std::to_string(seed);
      EXPECT_LT(with.value().iterations_run, without.value().iterations_run) << what;
      EXPECT_LT(stopped.ea_deg, drifted.ea_deg) << what;
      EXPECT_LT(stopped.ev, drifted.ev) << what;
      EXPECT_LT(stopped.hd_sym, input.hd_sym) << what;
    }
  }
}

// A coarse torus (a 36 x 18 grid: 10 and 20 degrees between rings, like the corpus torus) at
// high noise: with the range sigma of flat parts the filter takes the shape's bends for
// features and sharpens them into facets; with the wider sigma it averages them, and every
// figure ends below the input's. (The filter's rounds: with Taubin's low-pass for rounds, which
// such a mesh takes, the range sigma is not used.)
TEST(Adaptive, WidensTheRangeOnACoarseCurvedShapeWithoutCreases) {
  const TriMesh clean = test::torus(1.0, 0.4, 36, 18);
  AdaptiveOptions filter_rounds;
  filter_rounds.use_curved_lowpass = false;
  for (double sigma : {0.3, 0.5}) {
    const TriMesh noisy = test::add_noise(clean, sigma, 54);
    const WithAndWithout runs =
        run_with_and_without(noisy, &AdaptiveOptions::use_curved_range, filter_rounds);
    const QualityFigures input = evaluate_quality(noisy, clean), with = evaluate_quality(runs.with, clean),
                         without = evaluate_quality(runs.without, clean);
    std::printf(
        "sigma %.1f, Ea deg / Ev 1e-3 / Hd 1e-3: input %.2f / %.3f / %.2f, with %.2f / %.3f / %.2f, "
        "without %.2f / %.3f / %.2f\n",
        sigma, input.ea_deg, input.ev * 1e3, input.hd_sym * 1e3, with.ea_deg, with.ev * 1e3,
        with.hd_sym * 1e3, without.ea_deg, without.ev * 1e3, without.hd_sym * 1e3);
    EXPECT_LT(with.ea_deg, 0.8 * without.ea_deg) << "sigma " << sigma;
    EXPECT_LT(with.ev, 0.9 * without.ev) << "sigma " << sigma;
    EXPECT_LT(with.ea_deg, 0.5 * input.ea_deg) << "sigma " << sigma;
    EXPECT_LT(with.ev, input.ev) << "sigma " << sigma;
    EXPECT_LT(with.hd_sym, input.hd_sym) << "sigma " << sigma;
  }
}

// grid_cube(n) with each of its six sides on vertices of its own: open along the twelve edges.
TriMesh cube_of_unwelded_sides(int n) {
  const TriMesh cube = test::grid_cube(n);
  TriMesh split;
  std::map<std::pair<int, uint32_t>, uint32_t> index;  // (side, cube vertex) -> vertex
  for (const Triangle& t : cube.triangles) {
    const Vec3 normal =
        (cube.positions[t[1]] - cube.positions[t[0]]).cross(cube.positions[t[2]] - cube.positions[t[0]]);
    int axis = 0;
    normal.cwiseAbs().maxCoeff(&axis);
    const int side = 2 * axis + (normal[axis] > 0 ? 1 : 0);
    Triangle out;
    for (int k = 0; k < 3; ++k) {
      auto [it, added] =
          index.emplace(std::make_pair(side, t[k]), static_cast<uint32_t>(split.positions.size()));
      if (added) split.positions.push_back(cube.positions[t[k]]);
      out[k] = it->second;
    }
    split.triangles.push_back(out);
  }
  return split;
}

// The wider sigma is for shapes bent everywhere without creases. It stays off (the output bit
// for bit that of sigma_s) on CAD shapes, whose smoothed faces bend little between creases; on
// coarse ones (a cube of 8 x 8 per side, a 258-vertex octahedron), where the smoothing rounds
// creases into bends of 15-30 degrees but a lightly smoothed copy still shows them (with the
// wider sigma that octahedron at noise 0.15 ended at Ea 5.3 deg instead of 0.44, with Ev and
// the crease error above its input's); on a polyhedral torus (12 x 6: 30 and 60 degrees between
// rings), a third of whose edges are creases; and on open meshes, whose borders Taubin's
// smoothing holds still (an open sheet folded by 90 degrees; the cube's sides unwelded, as in
// the corpus's cube_split).
TEST(Adaptive, KeepsTheRangeOfFlatPartsOnCreasedAndOpenShapes) {
  const TriMesh shapes[] = {test::grid_cube(12),          test::subdivided_octahedron(4),
                            test::grid_cube(8),           test::subdivided_octahedron(3),
                            test::torus(1.0, 0.4, 12, 6), shapes::folded_sheet(24, 90),
                            cube_of_unwelded_sides(8)};
  for (const TriMesh& clean : shapes) {
    for (double sigma : {0.1, 0.2, 0.5}) {
      const WithAndWithout runs =
          run_with_and_without(test::add_noise(clean, sigma, 55), &AdaptiveOptions::use_curved_range);
      EXPECT_EQ(runs.with.positions, runs.without.positions)
          << clean.vertex_count() << " vertices, sigma " << sigma;
    }
  }
}

TEST(Adaptive, SpikePassRemovesImpulseNoiseThatTheFilterAloneKeeps) {
  const TriMesh clean = test::grid_cube(16);
  const TriMesh spiky = shapes::add_spikes(clean, 0.1, 1.0, 33);
  const double noisy_ea = evaluate_quality(spiky, clean).ea_deg;
  const WithAndWithout runs = run_with_and_without(spiky, &AdaptiveOptions::use_spike_removal);
  ASSERT_FALSE(HasFailure());
  const double ea_with = evaluate_quality(runs.with, clean).ea_deg;
  const double ea_without = evaluate_quality(runs.without, clean).ea_deg;
  std::printf("impulse noise: Ea %.2f, adaptive %.2f, without the spike pass %.2f\n", noisy_ea, ea_with,
              ea_without);
  EXPECT_LT(ea_with, 0.15 * noisy_ea);
  EXPECT_LT(ea_with, 0.5 * ea_without);
}

TEST(Adaptive, SpikePassLeavesCornersAndCreasesOfGaussianNoisyShapes) {
  // The octahedron's apexes have flat 1-rings: the 2-ring test must keep them.
  const TriMesh clean = test::subdivided_octahedron(4);
  const TriMesh noisy = test::add_noise(clean, 0.1, 34);
  const WithAndWithout runs = run_with_and_without(noisy, &AdaptiveOptions::use_spike_removal);
  ASSERT_FALSE(HasFailure());
  EXPECT_LT(evaluate_quality(runs.with, clean).ea_deg, evaluate_quality(runs.without, clean).ea_deg + 0.1);
}

TEST(Adaptive, RestoresTheEnclosedVolumeOfAClosedInput) {
  const TriMesh noisy = test::add_noise(test::torus(1.0, 0.4, 64, 32), 0.3, 35);
  AdaptiveOptions o;
  auto r = denoise_adaptive(noisy, o, {});
  ASSERT_TRUE(r.ok());
  EXPECT_NEAR(signed_volume(r.value().mesh) / signed_volume(noisy), 1.0, 1e-6);
  o.use_volume_correction = false;
  auto uncorrected = denoise_adaptive(noisy, o, {});
  ASSERT_TRUE(uncorrected.ok());
  EXPECT_GT(std::abs(signed_volume(uncorrected.value().mesh) / signed_volume(noisy) - 1.0), 1e-4);
}

// The Gaussian range weight alone lets the two sides of a crease mix a little in every pass
// (0.4 % per pair at the octahedron's 109 degrees), and over a run's rounds that rounds the
// crease; beyond what the noise explains the faces get no weight from each other.
TEST(Adaptive, RangeCutoffKeepsCreasesSharpWhereTheGaussianAloneRoundsThem) {
  const TriMesh clean = test::subdivided_octahedron(4);
  for (const double sigma : {0.1, 0.2}) {
    const TriMesh noisy = test::add_noise(clean, sigma, 41);
    const WithAndWithout runs = run_with_and_without(noisy, &AdaptiveOptions::use_range_cutoff);
    ASSERT_FALSE(HasFailure());
    const QualityFigures q_with = evaluate_quality(runs.with, clean),
                         q_without = evaluate_quality(runs.without, clean);
    std::printf("octahedron at %.1f: crease error %.2f deg with the cutoff, %.2f without; Ea %.2f, %.2f\n",
                sigma, q_with.crease_mae_deg, q_without.crease_mae_deg, q_with.ea_deg, q_without.ea_deg);
    EXPECT_LT(q_with.crease_mae_deg, 0.7 * q_without.crease_mae_deg);
    EXPECT_LT(q_with.ea_deg, q_without.ea_deg);
  }
}

// The cutoff follows the noise: at a high noise the normals of faces on one flat side differ by
// as much as a shallow crease would, and none of that is cut, so the filter smooths it as
// before.
TEST(Adaptive, RangeCutoffTakesNoNoiseForAFeature) {
  const TriMesh clean = test::grid_cube(16);
  const TriMesh noisy = test::add_noise(clean, 0.5, 42);
  const WithAndWithout runs = run_with_and_without(noisy, &AdaptiveOptions::use_range_cutoff);
  ASSERT_FALSE(HasFailure());
  const double ea_with = evaluate_quality(runs.with, clean).ea_deg,
               ea_without = evaluate_quality(runs.without, clean).ea_deg;
  std::printf("cube at 0.5: Ea %.2f deg with the cutoff, %.2f without\n", ea_with, ea_without);
  EXPECT_LT(ea_with, 1.02 * ea_without);
}

double rms_boundary_height(const TriMesh& mesh, const Adjacency& adj) {
  double sum = 0.0;
  std::size_t count = 0;
  for (std::size_t v = 0; v < mesh.vertex_count(); ++v) {
    if (!adj.fixed[v]) continue;
    sum += mesh.positions[v].z() * mesh.positions[v].z();
    ++count;
  }
  return std::sqrt(sum / static_cast<double>(count));
}

// ntf holds a boundary vertex where the noise left it; adaptive moves it to its faces' planes
// like any other, so an open scan's border comes out as smooth as its inside.
TEST(Adaptive, MovesBoundaryVerticesOnASmoothBorderToTheSurface) {
  const TriMesh clean = shapes::folded_sheet(16, 0);
  const TriMesh noisy = test::add_noise(clean, 0.2, 43);
  const Adjacency adj = build_adjacency(noisy);
  const WithAndWithout runs = run_with_and_without(noisy, &AdaptiveOptions::use_moving_boundary);
  ASSERT_FALSE(HasFailure());
  const double moved = rms_boundary_height(runs.with, adj), held = rms_boundary_height(runs.without, adj);
  std::printf(
      "open sheet: boundary vertices %.4f off the plane (RMS) when they move, %.4f held (input %.4f)\n",
      moved, held, rms_boundary_height(noisy, adj));
  EXPECT_LT(moved, 0.5 * held);
  EXPECT_LT(evaluate_quality(runs.with, clean).ea_deg, evaluate_quality(runs.without, clean).ea_deg);
}

// Where a boundary vertex's faces meet at a feature (the fold's two ends), their planes meet in a
// line that nothing would hold it on: it stays where it was.
TEST(Adaptive, HoldsBoundaryVerticesWhereTheirFacesMeetAtAFeature) {
  const TriMesh noisy = test::add_noise(shapes::folded_sheet(16, 60), 0.1, 44);
  auto r = denoise_adaptive(noisy, AdaptiveOptions{}, {});
  ASSERT_TRUE(r.ok());
  const Adjacency adj = build_adjacency(noisy);
  const TriMesh clean = shapes::folded_sheet(16, 60);
  int fold_ends = 0, moved = 0;
  for (std::size_t v = 0; v < noisy.vertex_count(); ++v) {
    if (!adj.fixed[v]) continue;
    if (clean.positions[v].x() == 0.0) {
      ++fold_ends;
      EXPECT_EQ(r.value().mesh.positions[v], noisy.positions[v]) << v;
    } else {
      moved += r.value().mesh.positions[v] != noisy.positions[v];
    }
  }
  EXPECT_EQ(fold_ends, 2);
  EXPECT_GT(moved, 50);
}

TEST(Adaptive, LeavesACleanMeshWhereItIs) {
  const TriMesh clean = test::grid_cube(12);
  auto r = denoise_adaptive(clean, AdaptiveOptions{}, {});
  ASSERT_TRUE(r.ok());
  EXPECT_LT(test::max_deviation_over_diagonal(clean, r.value().mesh), 1e-6);
}

TEST(Adaptive, RefusesOptionsOutOfRange) {
  const TriMesh mesh = test::grid_cube(4);
  AdaptiveOptions o;
  o.discrepancy = 0.0;
  EXPECT_EQ(denoise_adaptive(mesh, o, {}).status().code(), StatusCode::kUnprocessable);
  o = AdaptiveOptions{};
  o.vertex_passes = -1;
  EXPECT_EQ(denoise_adaptive(mesh, o, {}).status().code(), StatusCode::kUnprocessable);
  o = AdaptiveOptions{};
  o.range_cutoff = 0.0;
  EXPECT_EQ(denoise_adaptive(mesh, o, {}).status().code(), StatusCode::kUnprocessable);
}

}  // namespace
}  // namespace md
