// The adaptive method's residual pass, against what it must give back (detail and corners the
// rounds flattened or absorbed) and what it must not (noise, outliers).
#include <gtest/gtest.h>

#include <cmath>

#include "denoise/adaptive.h"
#include "eval/metrics.h"
#include "helpers.h"
#include "mesh/adjacency.h"
#include "mesh/shapes.h"
#include "methods/adaptive_test_helpers.h"

namespace md {
namespace {

// A coarse sphere (512 triangles) with bumps of 15 % of its radius: most edges bend by over 10
// degrees, and the filter flattens part of that as if it were noise. The residual pass gives the
// smooth part of what was removed back: the output lies closer to the clean surface, its dihedral
// angles closer to the clean ones. (With the shape share or the white share the stop comes so
// early on this mesh that the filter flattens next to nothing: both are off here, so that there is
// something to give.)
TEST(Adaptive, ResidualRestoreGivesBackDetailTheFilterFlattened) {
  TriMesh clean = test::subdivided_octahedron(3);
  for (Vec3& p : clean.positions) {
    const Vec3 u = p.normalized();
    p = u * (1.0 + 0.15 * std::sin(4 * u.x() + 1) * std::cos(3 * u.y()) * std::sin(5 * u.z() + 0.5));
  }
  const TriMesh noisy = test::add_noise(clean, 0.1, 37);
  AdaptiveOptions plain_stop;
  plain_stop.use_shape_share = false;
  plain_stop.use_white_share = false;
  plain_stop.use_curved_lowpass = false;  // the filter's rounds, whose flattening the pass gives back
  const test::WithAndWithout runs =
      test::run_with_and_without(noisy, &AdaptiveOptions::use_residual_restore, plain_stop);
  ASSERT_FALSE(HasFailure());
  const QualityFigures q_with = evaluate_quality(runs.with, clean),
                       q_without = evaluate_quality(runs.without, clean);
  std::printf("bumpy sphere: Ev %.3g with the residual pass, %.3g without; Ea %.2f, %.2f deg\n", q_with.ev,
              q_without.ev, q_with.ea_deg, q_without.ea_deg);
  EXPECT_LT(q_with.ev, 0.98 * q_without.ev);
  EXPECT_LT(q_with.ea_deg, q_without.ea_deg);
  EXPECT_LT(q_with.noncrease_mae_deg + q_with.crease_mae_deg,
            q_without.noncrease_mae_deg + q_without.crease_mae_deg);
}

// A cube of 12 x 12 per side with the corner x + y + z > 2.4 cut off: the cut's three corners,
// where it meets two faces of the cube (bends of 55, 55 and 90 degrees), are rounded by the rounds,
// a one-vertex feature. The residual pass gives it back when it averages the removed offsets once:
// averaged twice (beyond 2 deviations, as it was), the corner stays inside, and Hd_sym ends above
// the noisy input's for each of these seeds (19.30 / 20.04 / 14.04e-3 against 14.94 / 19.82 /
// 13.14); once, beyond 2.25, 14.22 / 14.17 / 12.11.
TEST(Adaptive, ResidualRestoreGivesBackACornerTheRoundsRounded) {
  const TriMesh clean = shapes::cut_corner_cube(12, 2.4);
  for (uint32_t seed : {60u, 61u, 62u}) {
    const TriMesh noisy = test::add_noise(clean, 0.1, seed);
    auto out = denoise_adaptive(noisy, {}, {});
    ASSERT_TRUE(out.ok()) << out.status().message();
    EXPECT_LT(evaluate_quality(out.value().mesh, clean).hd_sym, evaluate_quality(noisy, clean).hd_sym)
        << "seed " << seed;
  }
}

// A cube of 8 per side with the corner x + y + z > 2.4 cut off: the cut is a facet around one
// vertex, and the rounds absorb it into the cube's corner (the facet's centre goes out by about
// a grid step, 12 deviations of the noise). The averaged residual gives back too little of that;
// the move back of vertices that moved with their ring keeps each output's Hd_sym well below
// what the rounds made of it, and below the noisy input's on 7 of these 10 seeds (the rest end
// 1.06-1.48 x the input's: the facet's border is still rounded; README). The fold sides and the
// return of lone moves are off here, to see this return alone: with the fold sides, seed 104
// ends at 32.2e-3 whether the return is on or off (input 25.5e-3), the rest within 0.3e-3 of
// these figures; with the lone moves, seed 109 ends at 17.39e-3 (input 17.28e-3; 17.09 without).
TEST(Adaptive, AbsorbedFeatureReturnKeepsACornerCutOfOneRing) {
  const TriMesh clean = shapes::cut_corner_cube(8, 2.4);
  AdaptiveOptions this_return_alone;
  this_return_alone.use_fold_sides = false;
  this_return_alone.use_lone_move_return = false;
  int worse_than_input = 0;
  for (uint32_t seed = 100; seed < 110; ++seed) {
    const TriMesh noisy = test::add_noise(clean, 0.1, seed);
    const test::WithAndWithout runs =
        test::run_with_and_without(noisy, &AdaptiveOptions::use_absorbed_feature_restore, this_return_alone);
    ASSERT_FALSE(HasFailure());
    const double input = evaluate_quality(noisy, clean).hd_sym,
                 with = evaluate_quality(runs.with, clean).hd_sym,
                 without = evaluate_quality(runs.without, clean).hd_sym;
    std::printf("seed %u: Hd_sym %.2fe-3 with the return, %.2fe-3 without, input %.2fe-3\n", seed, 1e3 * with,
                1e3 * without, 1e3 * input);
    EXPECT_LT(with, 0.6 * without) << "seed " << seed;
    worse_than_input += with > input;
  }
  EXPECT_LE(worse_than_input, 3);
}

// A sphere of 2,048 triangles with six bumps a grid step wide and 0.3 of its radius high: each tip
// stands some 25 deviations of the noise over its ring, and the rounds sink the bump, the tip by
// about 5 deviations. That tip is still far off its ring after the rounds, no outlier taken back,
// and the move back returns it to 2.5 deviations of where it came in (2.53 here, after the volume
// restoration): the bumps' dihedral angles (48 edges over 30 degrees) end closer to the clean
// ones than without the return.
TEST(Adaptive, AbsorbedFeatureReturnGivesBackATipTheRoundsSank) {
  const TriMesh clean = shapes::bumped_sphere(4, 0.3, 0.1);
  std::vector<std::size_t> tips;
  for (std::size_t v = 0; v < clean.vertex_count(); ++v)
    if (clean.positions[v].cwiseAbs().maxCoeff() > 1.29) tips.push_back(v);
  ASSERT_EQ(tips.size(), 6u);
  for (uint32_t seed : {11u, 12u, 13u}) {
    const TriMesh noisy = test::add_noise(clean, 0.05, seed);
    AdaptiveOptions whole_target;  // the rounds sink the tips (the white share would stop them first)
    whole_target.use_white_share = false;
    const test::WithAndWithout runs =
        test::run_with_and_without(noisy, &AdaptiveOptions::use_absorbed_feature_restore, whole_target);
    ASSERT_FALSE(HasFailure());
    const double with = evaluate_quality(runs.with, clean).crease_mae_deg,
                 without = evaluate_quality(runs.without, clean).crease_mae_deg;
    std::printf("seed %u: crease error %.2f deg with the return, %.2f without, input %.2f\n", seed, with,
                without, evaluate_quality(noisy, clean).crease_mae_deg);
    EXPECT_LT(with, 0.8 * without) << "seed " << seed;
    const double bound = 2.5 * estimate_normal_noise(noisy, build_adjacency(noisy));
    for (std::size_t v : tips) {
      std::printf("  tip %zu: moved %.2f deviations with the return, %.2f without\n", v,
                  (runs.with.positions[v] - noisy.positions[v]).norm() / bound * 2.5,
                  (runs.without.positions[v] - noisy.positions[v]).norm() / bound * 2.5);
      EXPECT_LT((runs.with.positions[v] - noisy.positions[v]).norm(), 1.1 * bound) << "seed " << seed;
    }
  }
}

// Outliers are the filter's to take out: two neighbouring vertices of a flat face pushed off it
// by 8 deviations (with the spike pass off, so that the rounds take them back) move with their
// rings, each with the other, but each sat off its ring in the direction it was taken back from,
// and neither is given back.
TEST(Adaptive, AbsorbedFeatureReturnGivesNoOutlierBack) {
  const TriMesh clean = test::grid_cube(16);
  TriMesh noisy = test::add_noise(clean, 0.1, 43);
  const double noise = test::normal_part_of_noise(clean, 0.1);
  const Vec3 middle(0.0, 0.0, 1.0);  // of the face z = 1
  std::size_t v = 0;
  for (std::size_t i = 0; i < clean.vertex_count(); ++i)
    if ((clean.positions[i] - middle).norm() < (clean.positions[v] - middle).norm()) v = i;
  const Adjacency adj = build_adjacency(clean);
  const std::size_t pushed[] = {v, adj.neighbors[adj.neighbor_offsets[v]]};
  for (std::size_t i : pushed) noisy.positions[i].z() += 8.0 * noise;
  AdaptiveOptions no_spike_pass;
  no_spike_pass.use_spike_removal = false;
  const test::WithAndWithout runs =
      test::run_with_and_without(noisy, &AdaptiveOptions::use_absorbed_feature_restore, no_spike_pass);
  ASSERT_FALSE(HasFailure());
  for (std::size_t i : pushed) EXPECT_LT(std::abs(runs.with.positions[i].z() - 1.0), 2.0 * noise) << i;
  EXPECT_LT(test::rms_distance(runs.with, runs.without), 0.01 * noise);
}

// On a flat-faced cube the filter removes noise only: what it removed averages out, and the
// residual pass gives back next to nothing.
TEST(Adaptive, ResidualRestoreGivesNoNoiseBackOnFlatFaces) {
  const TriMesh clean = test::grid_cube(16);
  const TriMesh noisy = test::add_noise(clean, 0.2, 38);
  const test::WithAndWithout runs = test::run_with_and_without(noisy, &AdaptiveOptions::use_residual_restore);
  ASSERT_FALSE(HasFailure());
  const double noise = test::normal_part_of_noise(clean, 0.2);
  EXPECT_LT(test::rms_distance(runs.with, runs.without), 0.05 * noise);
  EXPECT_LT(evaluate_quality(runs.with, clean).ea_deg, evaluate_quality(runs.without, clean).ea_deg + 0.05);
}

// A cube of 20 per side with the corner x + y + z > 1.8 cut off, at 0.1: the rounds take the
// vertices beside the cut's slanted creases 7-8 deviations along the surface onto the crease line,
// their rings staying, and the crease error ends above the input's (these seeds: 6.76 / 6.98 /
// 6.25 deg against 6.13 / 6.44 / 5.76). Moved back to 4 deviations, it ends below (5.96 / 6.13 /
// 5.71), and so do Ea and Hd_sym.
TEST(Adaptive, LoneMoveReturnKeepsTheBandOfASlantedCrease) {
  const TriMesh clean = shapes::cut_corner_cube(20, 1.8);
  for (uint32_t seed : {80u, 82u, 83u}) {
    const TriMesh noisy = test::add_noise(clean, 0.1, seed);
    const auto [input, with, without] =
        test::quality_with_and_without(clean, noisy, &AdaptiveOptions::use_lone_move_return);
    EXPECT_GT(without.crease_mae_deg, input.crease_mae_deg) << "seed " << seed;
    EXPECT_LT(with.crease_mae_deg, input.crease_mae_deg) << "seed " << seed;
    EXPECT_LT(with.ea_deg, without.ea_deg) << "seed " << seed;
    EXPECT_LT(with.hd_sym, input.hd_sym) << "seed " << seed;
  }
}

// Noise along the normal moves no vertex beyond 4 deviations alone, so on plain cubes with it
// the return of lone moves changes nothing, bit for bit.
TEST(Adaptive, LoneMoveReturnLeavesNoiseAlongTheNormal) {
  for (int n : {12, 16}) {
    for (uint32_t seed : {90u, 91u, 92u}) {
      const TriMesh noisy = shapes::add_normal_noise(test::grid_cube(n), 0.1, seed);
      const test::WithAndWithout runs =
          test::run_with_and_without(noisy, &AdaptiveOptions::use_lone_move_return);
      EXPECT_EQ(runs.with.positions, runs.without.positions) << n << " per side, seed " << seed;
    }
  }
}

}  // namespace
}  // namespace md
