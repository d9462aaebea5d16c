// The adaptive method's unfolding (adaptive_folds.h): faces the noise folded over come right,
// along the surface, and no feature is taken for a fold.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "denoise/adaptive.h"
#include "eval/metrics.h"
#include "helpers.h"
#include "mesh/shapes.h"
#include "methods/adaptive_test_helpers.h"

namespace md {
namespace {

using test::run_with_and_without;
using test::WithAndWithout;

// Faces whose normal the noise turned past 90 degrees from every neighbour's side are folded
// over along the surface; the filter keeps their normals and the update moves vertices only
// along the normals, so without the unfold pass they stay folded.
TEST(Adaptive, UnfoldsAVertexPushedAlongAFlatSheetPastItsNeighbour) {
  const TriMesh clean = shapes::folded_sheet(8, 0);  // 9 x 9 vertices, spacing 0.25, in z = 0
  TriMesh pushed = clean;
  std::size_t centre = 0;
  for (std::size_t v = 0; v < clean.vertex_count(); ++v)
    if (clean.positions[v].norm() < clean.positions[centre].norm()) centre = v;
  pushed.positions[centre].x() += 1.5 * 0.25;
  ASSERT_GT(evaluate_quality(pushed, clean).flipped_faces, 0u);
  const WithAndWithout runs = run_with_and_without(pushed, &AdaptiveOptions::use_fold_repair);
  ASSERT_FALSE(HasFailure());
  const QualityFigures unfolded = evaluate_quality(runs.with, clean);
  std::printf("pushed vertex: %zu faces folded without the pass, %zu with; it ends %.3f from its place\n",
              evaluate_quality(runs.without, clean).flipped_faces, unfolded.flipped_faces,
              (runs.with.positions[centre] - clean.positions[centre]).norm());
  EXPECT_GT(evaluate_quality(runs.without, clean).flipped_faces, 0u);
  EXPECT_EQ(unfolded.flipped_faces, 0u);
  EXPECT_LT((runs.with.positions[centre] - clean.positions[centre]).norm(), 0.5 * 0.25);
  for (const Vec3& p : runs.with.positions) EXPECT_EQ(p.z(), 0.0);  // along the surface only
}

TEST(Adaptive, UnfoldsWhatHeavyNoiseFoldsOnACoarseCurvedMeshWithoutMovingItOffTheSurface) {
  const TriMesh clean = test::torus(1.0, 0.4, 24, 12);
  const TriMesh noisy = shapes::add_normal_noise(clean, 0.5, 45);
  // The folds the whole run of rounds makes (the drift stop ends it at round 31 of 40, leaving 15
  // folded faces to the repair instead of 18). 4 remain: 3 before a face with a side of its own
  // was no fold (kSqueezedArea), since this heavy noise leaves one with a side as large as a
  // star's tip has (Ea 24.46 deg then, 24.73 now).
  AdaptiveOptions all_rounds;
  all_rounds.use_drift_stop = false;
  const WithAndWithout runs = run_with_and_without(noisy, &AdaptiveOptions::use_fold_repair, all_rounds);
  ASSERT_FALSE(HasFailure());
  const QualityFigures unfolded = evaluate_quality(runs.with, clean),
                       folded = evaluate_quality(runs.without, clean);
  std::printf("coarse torus at 0.5: folded faces %zu -> %zu, Ea %.2f -> %.2f, Ev %.3f -> %.3f (1e-3)\n",
              folded.flipped_faces, unfolded.flipped_faces, folded.ea_deg, unfolded.ea_deg, 1e3 * folded.ev,
              1e3 * unfolded.ev);
  EXPECT_GT(folded.flipped_faces, 10u);
  EXPECT_LE(unfolded.flipped_faces, 4u);
  EXPECT_LT(unfolded.ea_deg, folded.ea_deg);
  EXPECT_LT(unfolded.ev, 1.02 * folded.ev);
}

// Where a folded face touches a crease, the crease's vertices move only along it: a vertex of a
// cube's side pushed past the top edge folds faces on both sides of that edge.
TEST(Adaptive, UnfoldsNextToACreaseWithoutCuttingIntoIt) {
  const TriMesh clean = test::grid_cube(8);  // spacing 0.25
  TriMesh pushed = clean;
  std::size_t below_edge = 0;
  for (std::size_t v = 0; v < clean.vertex_count(); ++v)
    if ((clean.positions[v] - Vec3(-1.0, 0.25, 0.75)).norm() < 1e-9) below_edge = v;
  ASSERT_EQ(clean.positions[below_edge], Vec3(-1.0, 0.25, 0.75));
  pushed.positions[below_edge].z() += 1.5 * 0.25;
  ASSERT_GT(evaluate_quality(pushed, clean).flipped_faces, 0u);
  auto r = denoise_adaptive(pushed, AdaptiveOptions{}, {});
  ASSERT_TRUE(r.ok());
  const TriMesh& out = r.value().mesh;
  double off_crease = 0.0;
  for (std::size_t v = 0; v < clean.vertex_count(); ++v) {
    const Vec3& p = clean.positions[v];
    if (p.x() == -1.0 && p.z() == 1.0)
      off_crease = std::max(off_crease, std::hypot(out.positions[v].x() + 1.0, out.positions[v].z() - 1.0));
  }
  std::printf("pushed past an edge: %zu faces folded after; the edge's vertices %.2e off it\n",
              evaluate_quality(out, clean).flipped_faces, off_crease);
  EXPECT_EQ(evaluate_quality(out, clean).flipped_faces, 0u);
  EXPECT_LT(off_crease, 1e-3);
}

// The torus's surface at p: distance to the tube's core circle minus the tube radius.
double torus_distance(const Vec3& p, double major, double minor) {
  return std::abs(std::hypot(std::hypot(p.x(), p.y()) - major, p.z()) - minor);
}

// The move is within the tangent plane: on a coarse curved mesh the 1-ring's centroid lies well
// inside the surface (here 0.08, a third of an edge), the vertex does not follow it there.
TEST(Adaptive, UnfoldsAlongTheSurfaceOfACoarseCurvedMesh) {
  const TriMesh clean = test::torus(1.0, 0.4, 24, 12);
  TriMesh pushed = clean;
  std::size_t outer = 0;  // a vertex on the outer equator
  for (std::size_t v = 0; v < clean.vertex_count(); ++v)
    if (clean.positions[v].x() > clean.positions[outer].x()) outer = v;
  pushed.positions[outer].y() += 1.5 * (2.0 * M_PI * 1.4 / 24.0);
  ASSERT_GT(evaluate_quality(pushed, clean).flipped_faces, 0u);
  auto r = denoise_adaptive(pushed, AdaptiveOptions{}, {});
  ASSERT_TRUE(r.ok());
  std::printf("pushed on the torus: %zu faces folded after, %.4f off the surface (pushed: %.4f)\n",
              evaluate_quality(r.value().mesh, clean).flipped_faces,
              torus_distance(r.value().mesh.positions[outer], 1.0, 0.4),
              torus_distance(pushed.positions[outer], 1.0, 0.4));
  EXPECT_EQ(evaluate_quality(r.value().mesh, clean).flipped_faces, 0u);
  EXPECT_LT(torus_distance(r.value().mesh.positions[outer], 1.0, 0.4),
            0.2 * torus_distance(pushed.positions[outer], 1.0, 0.4));
}

// A face on a crease or at a corner has neighbours on its own side: a 30 degree blade, an
// octahedron's apexes, a cube's corners, the rims of a capped cylinder, whose caps' long faces
// would outweigh a rim face's own side by area, and the tips of star prisms, where the other side
// outweighs it (below), under noise, come out as without the pass.
TEST(Adaptive, TakesNoFeatureForAFold) {
  const TriMesh meshes[] = {shapes::folded_sheet(16, 150), test::subdivided_octahedron(3), test::grid_cube(8),
                            shapes::capped_cylinder(24, 12, 1.0), shapes::star_prism(12, 2, 8, 0.7)};
  for (const TriMesh& mesh : meshes) {
    const WithAndWithout runs =
        run_with_and_without(test::add_noise(mesh, 0.1, 46), &AdaptiveOptions::use_fold_repair);
    ASSERT_FALSE(HasFailure());
    EXPECT_EQ(runs.with.positions, runs.without.positions);
  }
}

// A cone's rim faces (135 degrees between the normals) have its base's long faces in their ring:
// weighed by their whole area those outweighed the faces' own side, the rim read as folded, and
// the unfolding pulled it towards the base's centre (seed 700 at 0.1: crease error 5.09 -> 12.27
// deg, Hd_sym 18.52 -> 25.04e-3). The noise folds a few of its faces too (2-5 on these seeds): the
// pass unfolds those and leaves the rim as the rounds left it.
TEST(Adaptive, UnfoldsAConesFoldsWithoutTakingItsRimForOne) {
  const TriMesh clean = shapes::cone(32, 8);
  for (uint32_t seed : {46u, 48u, 50u}) {
    const TriMesh noisy = test::add_noise(clean, 0.1, seed);
    const test::QualityWithAndWithout q =
        test::quality_with_and_without(clean, noisy, &AdaptiveOptions::use_fold_repair);
    EXPECT_GT(q.without.flipped_faces, 0u) << "seed " << seed;
    EXPECT_EQ(q.with.flipped_faces, 0u) << "seed " << seed;
    EXPECT_LT(q.with.crease_mae_deg, q.without.crease_mae_deg + 0.1) << "seed " << seed;
    EXPECT_LT(q.with.crease_mae_deg, 0.5 * q.input.crease_mae_deg) << "seed " << seed;
    EXPECT_LT(q.with.hd_sym, 1.01 * q.without.hd_sym) << "seed " << seed;
    EXPECT_LT(q.with.hd_sym, q.input.hd_sym) << "seed " << seed;
  }
}

// A star prism's tips bend by 122 degrees, past a right angle: there a side face's ring (the faces
// sharing a vertex with it) holds more of the other side than of its own, and their sum turns
// from the face by just over 90 degrees, as a fold's would. The face's own side, of faces as large
// as the ring's, tells it from a fold, which squeezes its faces. Without it the unfolding pulled
// the tips' corners in (sides of 2 faces, seeds 800-801 at 0.1: Hd_sym 32.6 / 24.8e-3 in, 47.6 /
// 49.5 out; of one face, 26.4 in and 55.2 out).
TEST(Adaptive, TakesNoTipOfAStarForAFold) {
  for (int per_side : {1, 2}) {
    const TriMesh clean = shapes::star_prism(12, per_side, 8, 0.7);
    for (uint32_t seed : {800u, 801u, 802u}) {
      const test::QualityWithAndWithout q = test::quality_with_and_without(
          clean, test::add_noise(clean, 0.1, seed), &AdaptiveOptions::use_fold_repair);
      std::printf("star, sides of %d, seed %u: Hd_sym %.2f in, %.2f out (%.2f without the pass)\n", per_side,
                  seed, 1e3 * q.input.hd_sym, 1e3 * q.with.hd_sym, 1e3 * q.without.hd_sym);
      EXPECT_EQ(q.with.hd_sym, q.without.hd_sym) << per_side << " seed " << seed;
      EXPECT_LT(q.with.hd_sym, q.input.hd_sym) << per_side << " seed " << seed;
    }
  }
}

// A face alone (no face shares a vertex with it) has an empty ring, which the fold test passes by
// (the median of an empty ring, read once, brought the server down on a one-triangle upload:
// ServerTest.ErrorsAreProblemDocumentsThatSayWhatToFix). The lone triangle stays where it is.
TEST(Adaptive, UnfoldsBesideALoneTriangle) {
  TriMesh mesh = test::add_noise(test::grid_cube(8), 0.3, 47);
  const uint32_t first = static_cast<uint32_t>(mesh.vertex_count());
  mesh.positions.insert(mesh.positions.end(), {Vec3(3, 0, 0), Vec3(4, 0, 0), Vec3(3, 1, 0)});
  mesh.triangles.push_back({first, first + 1, first + 2});
  auto r = denoise_adaptive(mesh, AdaptiveOptions{}, {});
  ASSERT_TRUE(r.ok()) << r.status().message();
  for (uint32_t v = first; v < first + 3; ++v) EXPECT_EQ(r.value().mesh.positions[v], mesh.positions[v]);
  const TriMesh lone = {{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)}, {{0, 1, 2}}};
  EXPECT_TRUE(denoise_adaptive(lone, AdaptiveOptions{}, {}).ok());
}

}  // namespace
}  // namespace md
