// The adaptive method on curved meshes without creases: which ones it takes for such (coarse
// ones, and finer ones flat nowhere), that there the range sigma widens with its cutoff, and
// that coarse ones take Taubin's low-pass for rounds.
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

// Meshes with flat faces and creases are not smooth shapes, at low noise or high, and take no
// low-pass (the capped cylinder at 0.05, 7.4 % of its edges creases, reads as 0.09 coarse curved,
// which widens its range sigma a little): neither switch changes anything on them, bit for bit.
TEST(Adaptive, SmoothShapesAndTheLowpassLeaveFlatAndCreasedMeshesAlone) {
  const TriMesh shapes_with_creases[] = {shapes::grid_cube(16), shapes::capped_cylinder(48, 8, 2.0),
                                         shapes::cut_corner_cube(16, 2.0)};
  for (const TriMesh& clean : shapes_with_creases)
    for (double sigma : {0.05, 0.3}) {
      const TriMesh noisy = test::add_noise(clean, sigma, 61);
      EXPECT_EQ(curved_share_of(noisy, true), curved_share_of(noisy, false)) << "sigma " << sigma;
      EXPECT_EQ(adaptive::curved_shares(noisy, build_adjacency(noisy), {}).lowpass, 0.0) << "sigma " << sigma;
      for (bool AdaptiveOptions::*part :
           {&AdaptiveOptions::use_smooth_shapes, &AdaptiveOptions::use_curved_lowpass}) {
        const test::WithAndWithout runs = test::run_with_and_without(noisy, part);
        EXPECT_EQ(runs.with.positions, runs.without.positions) << "sigma " << sigma;
      }
    }
}

// Coarse tori (24 x 12 at 0.2, three seeds; 36 x 18 at 0.3 and 0.5) and a coarse sphere with four
// wide bumps (512 triangles, at 0.2, two seeds), their coarse share 1: the bilateral filter's
// rounds bend them towards the faces' averaged normals, Taubin's pairs keep their bends. Ea
// 2.02 / 1.76 / 2.00, 2.39 / 2.71 and 4.14 / 3.86 deg with the low-pass, 4.80 / 4.09 / 3.90, 3.65
// / 5.74 and 5.35 / 4.54 without; every figure ends below the input's. (Ev and Hd_sym are lower
// on most, higher on the 36 x 18 torus at 0.5: 3.76 against 2.76e-3, 16.29 against 12.51e-3.) The
// shape share of the stop is off: on the 24 x 12 torus at 0.2 it flips with the seed between a
// stop after 1-2 rounds and one after 17-18, which would compare stops, not rounds.
TEST(Adaptive, CoarseCurvedMeshesTakeTaubinsLowpassForRounds) {
  struct Case {
    TriMesh clean;
    double sigma;
    uint32_t seed;
  };
  const TriMesh torus = test::torus(1.0, 0.4, 24, 12), finer = test::torus(1.0, 0.4, 36, 18),
                bumps = shapes::bumped_sphere(3, 0.3, 0.4);
  const Case cases[] = {{torus, 0.2, 1},  {torus, 0.2, 2}, {torus, 0.2, 3}, {finer, 0.3, 54},
                        {finer, 0.5, 54}, {bumps, 0.2, 1}, {bumps, 0.2, 2}};
  AdaptiveOptions whole_target;
  whole_target.use_shape_share = false;
  for (const Case& c : cases) {
    const TriMesh noisy = test::add_noise(c.clean, c.sigma, c.seed);
    EXPECT_EQ(curved_share_of(noisy, false), 1.0) << "sigma " << c.sigma << " seed " << c.seed;
    const test::WithAndWithout runs =
        test::run_with_and_without(noisy, &AdaptiveOptions::use_curved_lowpass, whole_target);
    const QualityFigures input = evaluate_quality(noisy, c.clean),
                         with = evaluate_quality(runs.with, c.clean),
                         without = evaluate_quality(runs.without, c.clean);
    EXPECT_LT(with.ea_deg, 0.9 * without.ea_deg) << "sigma " << c.sigma << " seed " << c.seed;
    EXPECT_LT(with.ea_deg, input.ea_deg) << "sigma " << c.sigma << " seed " << c.seed;
    EXPECT_LT(with.ev, input.ev) << "sigma " << c.sigma << " seed " << c.seed;
    EXPECT_LT(with.hd_sym, input.hd_sym) << "sigma " << c.sigma << " seed " << c.seed;
  }
}

// Capped cylinders of 24 around with 12 rings and of 32 with 32: bent 11-15 degrees between faces
// around, with too few crease edges (2.0-5.1 %) to tell them from the coarse bunny, they read as
// coarse curved, and Taubin's low-pass rounds off their rims (seeds 1-2 at 0.1: crease error
// 50.1 / 52.6 and 49.5 / 53.0 deg against the input's 13.5 / 11.1 and 9.9 / 10.7). Their rims are
// lines of edges bent over 70 degrees, which the coarse curved meshes do not have: with them the
// shares are 0, and the crease error 2.3 / 2.5 and 2.9 / 2.4.
TEST(Adaptive, CreaseLinesKeepACappedCylinderFromTheLowpass) {
  const TriMesh cylinders[] = {shapes::capped_cylinder(24, 12, 1.0), shapes::capped_cylinder(32, 32, 2.0)};
  for (const TriMesh& clean : cylinders)
    for (uint32_t seed : {1u, 2u}) {
      const TriMesh noisy = test::add_noise(clean, 0.1, seed);
      const Adjacency adj = build_adjacency(noisy);
      const adaptive::CurvedShares with_lines = adaptive::curved_shares(noisy, adj, {}, true),
                                   without_lines = adaptive::curved_shares(noisy, adj, {}, false);
      EXPECT_EQ(with_lines.coarse, 0.0) << "seed " << seed;
      EXPECT_EQ(with_lines.lowpass, 0.0) << "seed " << seed;
      EXPECT_GT(without_lines.coarse, 0.7) << "seed " << seed;
      EXPECT_GT(without_lines.lowpass, 0.7) << "seed " << seed;
      const test::QualityWithAndWithout q =
          test::quality_with_and_without(clean, noisy, &AdaptiveOptions::use_crease_lines);
      EXPECT_GT(q.without.crease_mae_deg, 3.0 * q.input.crease_mae_deg) << "seed " << seed;
      EXPECT_LT(q.with.crease_mae_deg, 0.4 * q.input.crease_mae_deg) << "seed " << seed;
      EXPECT_LT(q.with.ea_deg, 0.3 * q.input.ea_deg) << "seed " << seed;
      EXPECT_LT(q.with.ev, q.input.ev) << "seed " << seed;
      EXPECT_LT(q.with.hd_sym, q.input.hd_sym) << "seed " << seed;
    }
}

// A torus of 24 x 12, bent 15-30 degrees between faces: with the narrow cutoff (52 degrees)
// inside the wide sigma, noise put some of its bends over the cut and others not, and the
// rounds sharpened those into facets (seeds 1-3 at 0.2: crease error 4.15 / 2.64 / 8.08 deg, Ea
// 5.22 / 4.38 / 6.73); with the cutoff widened with the sigma, 2.59 / 2.50 / 6.36 and 4.80 /
// 4.09 / 6.12. (The filter's rounds, which this torus no longer takes: see the low-pass below.)
TEST(Adaptive, TheWidenedCutoffKeepsACoarseTorusFromFaceting) {
  const TriMesh clean = test::torus(1.0, 0.4, 24, 12);
  AdaptiveOptions filter_rounds;
  filter_rounds.use_curved_lowpass = false;
  for (uint32_t seed : {1u, 2u, 3u}) {
    const TriMesh noisy = test::add_noise(clean, 0.2, seed);
    const test::WithAndWithout runs =
        test::run_with_and_without(noisy, &AdaptiveOptions::use_widened_cutoff, filter_rounds);
    const QualityFigures with = evaluate_quality(runs.with, clean),
                         without = evaluate_quality(runs.without, clean);
    EXPECT_LT(with.crease_mae_deg, without.crease_mae_deg) << "seed " << seed;
    EXPECT_LT(with.ea_deg, without.ea_deg) << "seed " << seed;
  }
}

}  // namespace
}  // namespace md
