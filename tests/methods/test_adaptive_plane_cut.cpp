// The adaptive method's plane cut: a face on a plane takes no neighbour whose normal the noise
// cannot explain, so a crease that the mesh's edges cross at a slant stays a crease.
#include <gtest/gtest.h>

#include "denoise/adaptive.h"
#include "eval/metrics.h"
#include "helpers.h"
#include "mesh/shapes.h"
#include "methods/adaptive_test_helpers.h"

namespace md {
namespace {

// A cube of 16 per side with the corner x + y + z > 2 cut off: the cut's three creases (55
// degrees) cross the grid's triangles, which bend 30-50 degrees there, below the range cutoff's
// floor of 52. Without the cut, the cube's faces averaged that band in and rounded the creases,
// and these seeds ended with a crease error above the noisy input's (6.37 / 6.54 / 6.88 deg
// against 5.97 / 5.87 / 5.74); with it every figure ends below the input's and below the run
// without it (over seeds 40-59: Ea 1.38 -> 1.01 deg, Hd_sym 10.66 -> 8.05e-3). The fold sides
// and the return of lone moves are off here, to see the cut alone: the fold sides take some of
// this band for the side of a fold (seed 46 ends at a crease error of 6.00 deg with them alone,
// test_adaptive_fold_sides.cpp), and the lone moves' return keeps the band too (seed 46 without
// the cut: 5.92 deg).
TEST(Adaptive, PlaneCutKeepsACreaseThatCrossesTheTriangles) {
  const TriMesh clean = shapes::cut_corner_cube(16, 2.0);
  AdaptiveOptions the_cut_alone;
  the_cut_alone.use_fold_sides = false;
  the_cut_alone.use_lone_move_return = false;
  for (uint32_t seed : {46u, 47u, 48u}) {
    const TriMesh noisy = test::add_noise(clean, 0.1, seed);
    const auto [input, with, without] =
        test::quality_with_and_without(clean, noisy, &AdaptiveOptions::use_plane_cut, the_cut_alone);
    EXPECT_GT(without.crease_mae_deg, input.crease_mae_deg) << "seed " << seed;
    EXPECT_LT(with.crease_mae_deg, input.crease_mae_deg) << "seed " << seed;
    EXPECT_LT(with.hd_sym, input.hd_sym) << "seed " << seed;
    EXPECT_LT(with.crease_mae_deg, without.crease_mae_deg) << "seed " << seed;
    EXPECT_LT(with.hd_sym, without.hd_sym) << "seed " << seed;
    EXPECT_LT(with.ea_deg, without.ea_deg) << "seed " << seed;
  }
}

// On a coarse curved mesh the faces bend from each other by more than the noise explains, and
// there the cut would take the shape's bends for creases: it stands down, bit for bit.
TEST(Adaptive, PlaneCutLeavesCoarseCurvedMeshesAlone) {
  const TriMesh clean = test::torus(1.0, 0.4, 24, 12);
  for (double sigma : {0.1, 0.3}) {
    const test::WithAndWithout runs =
        test::run_with_and_without(test::add_noise(clean, sigma, 54), &AdaptiveOptions::use_plane_cut);
    EXPECT_EQ(runs.with.positions, runs.without.positions) << "sigma " << sigma;
  }
}

}  // namespace
}  // namespace md
