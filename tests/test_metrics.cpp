// METRICS.md figures against values computed by hand on tiny meshes.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "eval/metrics.h"
#include "eval/surface_distance.h"
#include "helpers.h"

namespace md {
namespace {

TEST(Metrics, PointTriangleDistanceInEveryRegion) {
  const Vec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  EXPECT_NEAR(point_triangle_distance_sq(Vec3(0.25, 0.25, 1), a, b, c), 1.0, 1e-15);     // interior
  EXPECT_NEAR(point_triangle_distance_sq(Vec3(2, 0, 0), a, b, c), 1.0, 1e-15);           // vertex b
  EXPECT_NEAR(point_triangle_distance_sq(Vec3(-1, -1, 0), a, b, c), 2.0, 1e-15);         // vertex a
  EXPECT_NEAR(point_triangle_distance_sq(Vec3(0.5, -1, 0), a, b, c), 1.0, 1e-15);        // edge ab
  EXPECT_NEAR(point_triangle_distance_sq(Vec3(1, 1, 0), a, b, c), 0.5, 1e-15);           // edge bc
  EXPECT_NEAR(point_triangle_distance_sq(Vec3(0.5, 0.5, 3), a, b, b), 0.25 + 9, 1e-12);  // degenerate
}

TEST(Metrics, TreeDistanceEqualsBruteForce) {
  const TriMesh m = test::add_noise(test::torus(1, 0.3, 24, 12), 0.3, 2);
  const SurfaceDistance tree(m);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1.6, 1.6);
  for (int k = 0; k < 200; ++k) {
    const Vec3 p(u(rng), u(rng), u(rng) * 0.5);
    double brute = INFINITY;
    for (const Triangle& t : m.triangles)
      brute = std::min(
          brute, point_triangle_distance_sq(p, m.positions[t[0]], m.positions[t[1]], m.positions[t[2]]));
    EXPECT_NEAR(tree.distance(p), std::sqrt(brute), 1e-14);
  }
}

TEST(Metrics, ScaledOctahedronByHand) {
  const TriMesh truth = test::subdivided_octahedron(0);  // |x|+|y|+|z| = 1
  TriMesh result = truth;
  for (Vec3& p : result.positions) p *= 1.01;
  const QualityFigures q = evaluate_quality(result, truth);
  const double diag = 2.0 * std::sqrt(3.0);
  EXPECT_NEAR(q.ea_deg, 0.0, 1e-6);
  EXPECT_NEAR(q.ev, 0.01 / diag, 1e-12);  // result vertices: 0.01 to the truth's vertices
  EXPECT_NEAR(q.ev_gt2res, 0.01 / std::sqrt(3.0) / diag, 1e-12);  // truth vertices: to the face planes
  EXPECT_NEAR(q.hd_sym, 0.01 / diag, 1e-12);
  EXPECT_EQ(q.frac_gt_within, 0.0);  // 0.0058 > 0.001 x scale (2)
  EXPECT_NEAR(q.volume_change_pct, (1.01 * 1.01 * 1.01 - 1) * 100, 1e-9);
  EXPECT_NEAR(q.crease_mae_deg, 0.0, 1e-6);  // all 12 edges are 70.5-degree creases
  EXPECT_EQ(q.noncrease_mae_deg, 0.0);
  EXPECT_EQ(q.flipped_faces, 0u);
}

TEST(Metrics, FlippedFaceAndHingeByHand) {
  TriMesh truth;
  truth.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  truth.triangles = {{0, 1, 2}, {1, 3, 2}};
  TriMesh folded = truth;  // vertex 3 lifted so the second face turns by 20 degrees about edge 1-2
  // Vertex 3 is sqrt(1/2) from the hinge line x + y = 1; lifting it by that x tan(20) folds 20 degrees.
  const double h = std::sqrt(0.5) * std::tan(20.0 * M_PI / 180.0);
  folded.positions[3] = Vec3(1, 1, h);
  const QualityFigures q = evaluate_quality(folded, truth);
  EXPECT_NEAR(q.noncrease_mae_deg, 20.0, 1e-9);  // the one interior edge, flat in the truth
  EXPECT_NEAR(q.ea_deg, 10.0, 1e-9);             // one face 0, one face 20
  EXPECT_NEAR(q.ea_max_deg, 20.0, 1e-9);
  EXPECT_TRUE(std::isnan(q.volume_change_pct));  // open mesh: no volume
  TriMesh flipped = truth;
  flipped.positions[3] = Vec3(0.2, 0.2, 0);  // across edge 1-2: the face's normal points down
  const QualityFigures f = evaluate_quality(flipped, truth);
  EXPECT_EQ(f.flipped_faces, 1u);
  EXPECT_NEAR(f.ea_max_deg, 180.0, 1e-6);
}

}  // namespace
}  // namespace md
