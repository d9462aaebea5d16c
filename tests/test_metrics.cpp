// METRICS.md figures against values computed by hand on tiny meshes.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "eval/feature_accuracy.h"
#include "eval/metrics.h"
#include "eval/surface_distance.h"
#include "helpers.h"
#include "mesh/shapes.h"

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

// A grid cube's features by hand: 8 corners, 12 edges of n - 1 crease vertices between them.
TEST(FeatureAccuracy, TheCubesDihedralFeaturesAreItsEdgesAndCorners) {
  const int n = 6;
  const TriMesh cube = shapes::grid_cube(n);
  const std::vector<FeatureClass> classes = dihedral_classes(cube, 30.0);
  std::size_t corners = 0, creases = 0;
  for (std::size_t v = 0; v < classes.size(); ++v) {
    const Vec3& p = cube.positions[v];
    const int on_faces = (std::abs(std::abs(p.x()) - 1) < 1e-9) + (std::abs(std::abs(p.y()) - 1) < 1e-9) +
                         (std::abs(std::abs(p.z()) - 1) < 1e-9);
    const FeatureClass expected = on_faces == 3   ? FeatureClass::kCorner
                                  : on_faces == 2 ? FeatureClass::kCrease
                                                  : FeatureClass::kSurface;
    EXPECT_EQ(classes[v], expected) << v;
    corners += classes[v] == FeatureClass::kCorner;
    creases += classes[v] == FeatureClass::kCrease;
  }
  EXPECT_EQ(corners, 8u);
  EXPECT_EQ(creases, 12u * (n - 1));
  // A classification compared with itself scores 1 everywhere; everything called surface
  // finds nothing (recall 0, precision undefined).
  const FeatureAccuracy same = feature_accuracy(classes, classes);
  EXPECT_EQ(same.crease.f1(), 1.0);
  EXPECT_EQ(same.corner.f1(), 1.0);
  EXPECT_EQ(same.feature.f1(), 1.0);
  const FeatureAccuracy none = feature_accuracy(std::vector<FeatureClass>(classes.size()), classes);
  EXPECT_EQ(none.feature.recall(), 0.0);
  EXPECT_TRUE(std::isnan(none.feature.precision()));
}

// Counts by hand: a corner taken for a crease is wrong for both classes, right as a feature.
TEST(FeatureAccuracy, PrecisionRecallAndF1ByHand) {
  using C = FeatureClass;
  const std::vector<C> reference = {C::kCorner, C::kCrease, C::kCrease, C::kSurface, C::kSurface, C::kNone};
  const std::vector<C> predicted = {C::kCrease, C::kCrease, C::kSurface, C::kCrease, C::kSurface, C::kCorner};
  const FeatureAccuracy a = feature_accuracy(predicted, reference);
  EXPECT_EQ(a.crease.predicted, 3u);
  EXPECT_EQ(a.crease.actual, 2u);
  EXPECT_EQ(a.crease.correct, 1u);
  EXPECT_DOUBLE_EQ(a.crease.f1(), 2 * (1.0 / 3) * 0.5 / (1.0 / 3 + 0.5));
  EXPECT_EQ(a.corner.correct, 0u);
  EXPECT_EQ(a.corner.f1(), 0.0);
  EXPECT_EQ(a.feature.predicted, 4u);
  EXPECT_EQ(a.feature.actual, 3u);
  EXPECT_EQ(a.feature.correct, 2u);  // vertices 0 and 1
  EXPECT_DOUBLE_EQ(a.feature.precision(), 0.5);
  EXPECT_DOUBLE_EQ(a.feature.recall(), 2.0 / 3);
}

}  // namespace
}  // namespace md
