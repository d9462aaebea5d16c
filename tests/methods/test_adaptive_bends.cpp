// The adaptive method's return of grown bends, against what it must give back (the wedges the
// filter makes of a smooth mesh's tips) and what it must leave (creases, noise).
#include <gtest/gtest.h>

#include <cmath>

#include "denoise/adaptive.h"
#include "eval/metrics.h"
#include "helpers.h"
#include "mesh/adjacency.h"
#include "mesh/interior_edges.h"
#include "mesh/shapes.h"
#include "methods/adaptive_test_helpers.h"

namespace md {
namespace {

// An octahedron of 512 triangles on the unit sphere with every seventh vertex pushed out to 1.3,
// Loop-subdivided twice (8,192 triangles): a smooth shape with tips, whose faces bend 30-50
// degrees from each other there, like the bench's subdivided bunny.
TriMesh smooth_shape_with_tips() {
  TriMesh coarse = shapes::subdivided_octahedron(3);
  for (std::size_t v = 0; v < coarse.positions.size(); ++v)
    coarse.positions[v] = coarse.positions[v].normalized() * (v % 7 == 0 ? 1.3 : 1.0);
  return shapes::loop_subdivided(coarse, 2);
}

// Over the clean mesh's edges that bend by more than 30 degrees: the mean of the result's bend
// minus the clean one (positive: sharpened), in degrees.
double mean_sharpening_deg(const TriMesh& result, const TriMesh& clean) {
  const std::vector<Vec3> nr = face_normals(result), nc = face_normals(clean);
  const Adjacency adj = build_adjacency(clean);
  auto bend = [](const Vec3& a, const Vec3& b) {
    return std::acos(std::clamp(a.dot(b), -1.0, 1.0)) * 180 / M_PI;
  };
  double sum = 0.0;
  int count = 0;
  for_each_interior_edge(clean, adj, [&](uint32_t, uint32_t, uint32_t f0, uint32_t f1) {
    const double truth = bend(nc[f0], nc[f1]);
    if (truth <= 30.0) return;
    sum += bend(nr[f0], nr[f1]) - truth;
    ++count;
  });
  return count ? sum / count : 0.0;
}

// At sigma 0.05 the filter sharpens the tips (their edges come out 4-5 degrees above the clean
// bends on average, the crease error rises from 3.7 to 5.8 deg). The return takes back part of
// that for each seed, and the crease error falls on average (5.84 -> 5.23 deg over seeds 1-8).
TEST(Adaptive, BendReturnTakesBackTheSharpeningOfTips) {
  const TriMesh clean = smooth_shape_with_tips();
  double crease_with = 0.0, crease_without = 0.0;
  for (uint32_t seed = 1; seed <= 4; ++seed) {
    const TriMesh noisy = test::add_noise(clean, 0.05, seed);
    const test::WithAndWithout runs = test::run_with_and_without(noisy, &AdaptiveOptions::use_bend_return);
    ASSERT_FALSE(HasFailure());
    const double with = mean_sharpening_deg(runs.with, clean),
                 without = mean_sharpening_deg(runs.without, clean);
    std::printf("seed %u: tips sharpened by %.2f deg with the return, %.2f without\n", seed, with, without);
    EXPECT_GT(without, 2.0) << "seed " << seed << ": the filter no longer sharpens these tips";
    EXPECT_LT(with, without - 0.5) << "seed " << seed;
    crease_with += evaluate_quality(runs.with, clean).crease_mae_deg;
    crease_without += evaluate_quality(runs.without, clean).crease_mae_deg;
  }
  EXPECT_LT(crease_with, 0.95 * crease_without);
}

// On a cube every face has neighbours on its own plane: no tip, and a crease the rounds made
// straight again (wherever the noise blunted it) stays straight. The return leaves the output
// exactly as it was, at low noise and at noise above its ceiling.
TEST(Adaptive, BendReturnLeavesCreasesAlone) {
  const TriMesh clean = test::grid_cube(16);
  for (double sigma : {0.1, 0.3}) {
    const TriMesh noisy = test::add_noise(clean, sigma, 47);
    const test::WithAndWithout runs = test::run_with_and_without(noisy, &AdaptiveOptions::use_bend_return);
    ASSERT_FALSE(HasFailure());
    EXPECT_EQ(test::rms_distance(runs.with, runs.without), 0.0) << "sigma " << sigma;
  }
}

// A smooth torus bends by 7.5-15 degrees between faces, more than the noise over the face spacing
// says: the bends' own spread is the bend noise there, and nothing is taken back.
TEST(Adaptive, BendReturnTakesNoNoiseBackOnASmoothTorus) {
  const TriMesh clean = shapes::torus(1.0, 0.4, 48, 24);
  const TriMesh noisy = test::add_noise(clean, 0.05, 48);
  const test::WithAndWithout runs = test::run_with_and_without(noisy, &AdaptiveOptions::use_bend_return);
  ASSERT_FALSE(HasFailure());
  EXPECT_LT(evaluate_quality(runs.with, clean).ea_deg, evaluate_quality(runs.without, clean).ea_deg + 0.02);
}

}  // namespace
}  // namespace md
