// The adaptive method on curved meshes without creases: which ones it takes for such (coarse
// ones, and finer ones flat nowhere), and that there the range sigma widens with its cutoff.
#include <gtest/gtest.h>

#include "denoise/adaptive.h"
#include "denoise/adaptive_regime.h"
#include "eval/metrics.h"
#include "helpers.h"
#include "mesh/adjacency.h"
#include "mesh/shapes.h"
#include "methods/adaptive_test_helpers.h"

namespace md {
namespace {

double curved_share_of(const TriMesh& mesh, bool smooth_shapes) {
  return adaptive::curved_share(mesh, build_adjacency(mesh), smooth_shapes, {});
}

// Its 75th percentile bend is below the coarse curved meshes' (their share 0), but few of its
// edges are flat and none is a crease: a smooth shape, where the wide sigma ends closer to the
// clean normals than the narrow one, which takes its bends for features (seeds 1-2 at 0.05 and
// 0.1: Ea 1.31 / 1.33 / 2.03 / 1.92 deg against 1.56 / 1.55 / 2.18 / 2.04).
TEST(Adaptive, ASmoothShapeFlatNowhereTakesTheWiderRangeSigma) {
  const TriMesh clean = shapes::bumped_sphere(4, 0.15, 0.15);  // 2,048 triangles
  for (double sigma : {0.05, 0.1})
    for (uint32_t seed : {1u, 2u}) {
      const TriMesh noisy = test::add_noise(clean, sigma, seed);
      EXPECT_EQ(curved_share_of(noisy, false), 0.0) << "sigma " << sigma << " seed " << seed;
      EXPECT_EQ(curved_share_of(noisy, true), 1.0) << "sigma " << sigma << " seed " << seed;
      const test::WithAndWithout runs =
          test::run_with_and_without(noisy, &AdaptiveOptions::use_smooth_shapes);
      EXPECT_LT(mean_normal_error_deg(runs.with, clean), mean_normal_error_deg(runs.without, clean))
          << "sigma " << sigma << " seed " << seed;
    }
}

// Meshes with flat faces and creases are not smooth shapes, at low noise or high: the switch
// changes nothing on them, bit for bit.
TEST(Adaptive, SmoothShapesLeaveFlatAndCreasedMeshesAlone) {
  const TriMesh shapes_with_creases[] = {shapes::grid_cube(16), shapes::capped_cylinder(48, 8, 2.0),
                                         shapes::cut_corner_cube(16, 2.0)};
  for (const TriMesh& clean : shapes_with_creases)
    for (double sigma : {0.05, 0.3}) {
      const TriMesh noisy = test::add_noise(clean, sigma, 61);
      EXPECT_EQ(curved_share_of(noisy, true), curved_share_of(noisy, false)) << "sigma " << sigma;
      const test::WithAndWithout runs =
          test::run_with_and_without(noisy, &AdaptiveOptions::use_smooth_shapes);
      EXPECT_EQ(runs.with.positions, runs.without.positions) << "sigma " << sigma;
    }
}

// A torus of 24 x 12, bent 15-30 degrees between faces: with the narrow cutoff (52 degrees)
// inside the wide sigma, noise put some of its bends over the cut and others not, and the
// rounds sharpened those into facets (seeds 1-3 at 0.2: crease error 4.15 / 2.64 / 8.08 deg, Ea
// 5.22 / 4.38 / 6.73); with the cutoff widened with the sigma, 2.59 / 2.50 / 6.36 and 4.80 /
// 4.09 / 6.12.
TEST(Adaptive, TheWidenedCutoffKeepsACoarseTorusFromFaceting) {
  const TriMesh clean = test::torus(1.0, 0.4, 24, 12);
  for (uint32_t seed : {1u, 2u, 3u}) {
    const TriMesh noisy = test::add_noise(clean, 0.2, seed);
    const test::WithAndWithout runs = test::run_with_and_without(noisy, &AdaptiveOptions::use_widened_cutoff);
    const QualityFigures with = evaluate_quality(runs.with, clean),
                         without = evaluate_quality(runs.without, clean);
    EXPECT_LT(with.crease_mae_deg, without.crease_mae_deg) << "seed " << seed;
    EXPECT_LT(with.ea_deg, without.ea_deg) << "seed " << seed;
  }
}

}  // namespace
}  // namespace md
