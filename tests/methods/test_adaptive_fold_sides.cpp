// The adaptive method's fold sides: a face beside a fold that follows the mesh's edges and bends
// less than the range cutoff's floor is held to its own side, as a face on a plane is.
#include <gtest/gtest.h>

#include <cmath>

#include "denoise/adaptive.h"
#include "denoise/adaptive_folds.h"
#include "denoise/face_ops.h"
#include "eval/metrics.h"
#include "helpers.h"
#include "mesh/shapes.h"
#include "methods/adaptive_test_helpers.h"

namespace md {
namespace {

constexpr double kNoiseDistance = 0.2;  // normals this close agree (a bend of 11.5 degrees)

// The marks of the plane cut (kPlaneShare 0.75) and of the fold sides on a sheet with the face
// normals `normals`, which came in as `input_normals`, at the noise distance `noise_distance`.
struct Marks {
  std::vector<uint8_t> plane, with_folds;
};
Marks marks_of(const TriMesh& sheet, const std::vector<Vec3>& normals, const std::vector<Vec3>& input_normals,
               double noise_distance = kNoiseDistance) {
  const Adjacency adj = build_adjacency(sheet);
  const FaceRing ring = build_face_ring(sheet, adj);
  std::vector<double> agreement;
  ring_agreement(ring, normals, noise_distance, 1, agreement);
  Marks marks;
  mark_faces_on_plane(agreement, 0.75, 1, marks.plane);
  marks.with_folds = marks.plane;
  adaptive::mark_fold_sides(ring, normals, input_normals, agreement, noise_distance, 1, marks.with_folds);
  return marks;
}

// The faces that touch the fold line x = 0 of a folded_sheet, away from the border (|y| < 0.6),
// which crosses the fold at both ends and cuts the rings there short.
std::vector<uint32_t> faces_on_the_fold(const TriMesh& sheet) {
  std::vector<uint32_t> faces;
  for (uint32_t f = 0; f < sheet.face_count(); ++f) {
    bool on_fold = false, inside = true;
    for (uint32_t v : sheet.triangles[f]) {
      on_fold = on_fold || std::abs(sheet.positions[v].x()) < 1e-9;
      inside = inside && std::abs(sheet.positions[v].y()) < 0.6;
    }
    if (on_fold && inside) faces.push_back(f);
  }
  return faces;
}

TEST(AdaptiveFolds, TheSidesOfAFoldAlongTheEdgesAreHeldToThemselves) {
  const TriMesh sheet = shapes::folded_sheet(12, 45);
  const std::vector<Vec3> normals = face_normals(sheet);
  const Marks marks = marks_of(sheet, normals, normals);
  int newly = 0;
  for (uint32_t f : faces_on_the_fold(sheet)) {
    EXPECT_TRUE(marks.with_folds[f]) << "face " << f;
    newly += marks.with_folds[f] && !marks.plane[f];
  }
  EXPECT_GT(newly, 0) << "the plane cut alone already held every face beside the fold";
  for (uint32_t f = 0; f < sheet.face_count(); ++f) {
    if (marks.plane[f]) {
      EXPECT_TRUE(marks.with_folds[f]) << "face " << f << " lost its plane mark";
    }
  }
}

// The same normals now, but the other side came in halfway between the two: the band of
// triangles a slanted crease bends, which the rounds pulled onto one side. It is not a side,
// though the same normals, come in as they are, are.
TEST(AdaptiveFolds, ABandTheRoundsPulledOntoOneSideIsNotASide) {
  const TriMesh sheet = shapes::folded_sheet(12, 45);
  const std::vector<Vec3> normals = face_normals(sheet);
  const Marks as_they_came = marks_of(sheet, normals, normals);
  ASSERT_NE(as_they_came.with_folds, as_they_came.plane)
      << "the fold's sides are not marked: the test shows nothing";
  std::vector<Vec3> input = normals;
  const Vec3 flat(0, 0, 1);
  for (uint32_t f = 0; f < sheet.face_count(); ++f)
    if (normals[f].dot(flat) < 0.99) input[f] = (normals[f] + flat).normalized();
  const Marks marks = marks_of(sheet, normals, input);
  for (uint32_t f = 0; f < sheet.face_count(); ++f)
    EXPECT_EQ(marks.with_folds[f], marks.plane[f]) << "face " << f;
}

// A bend of 17 degrees (a normal difference of 0.30, under 1.5 noise distances) is one the
// noise can put between faces: no face beside it is taken for a side. At a noise distance of
// 0.15 (1.5 of them 0.225) the same bend is a fold.
TEST(AdaptiveFolds, ABendTheNoiseCouldMakeIsNoFold) {
  const TriMesh sheet = shapes::folded_sheet(12, 17);
  const std::vector<Vec3> normals = face_normals(sheet);
  const Marks at_less_noise = marks_of(sheet, normals, normals, 0.15);
  ASSERT_NE(at_less_noise.with_folds, at_less_noise.plane) << "no fold at less noise: the test shows nothing";
  const Marks marks = marks_of(sheet, normals, normals);
  int off_plane = 0;
  for (uint32_t f : faces_on_the_fold(sheet)) off_plane += !marks.plane[f];
  EXPECT_GT(off_plane, 0) << "the bend is within the noise distance: the test shows nothing";
  for (uint32_t f = 0; f < sheet.face_count(); ++f)
    EXPECT_EQ(marks.with_folds[f], marks.plane[f]) << "face " << f;
}

// The bench's sheet folded 45 degrees at 0.1: without the fold sides the faces beside the fold
// average the other side in and the crease error ends above the input's on every draw (bench/
// robustness: 5.25 -> 12.07 deg); with them it ends below, and so do Ea and Hd_sym.
TEST(Adaptive, FoldSidesKeepAFoldBelowTheRangeCutoff) {
  const TriMesh clean = shapes::folded_sheet(24, 45);
  for (uint32_t seed : {71u, 72u, 73u}) {
    const TriMesh noisy = test::add_noise(clean, 0.1, seed);
    const auto [input, with, without] =
        test::quality_with_and_without(clean, noisy, &AdaptiveOptions::use_fold_sides);
    EXPECT_GT(without.crease_mae_deg, input.crease_mae_deg) << "seed " << seed;
    EXPECT_LT(with.crease_mae_deg, input.crease_mae_deg) << "seed " << seed;
    EXPECT_LT(with.ea_deg, input.ea_deg) << "seed " << seed;
    EXPECT_LT(with.hd_sym, input.hd_sym) << "seed " << seed;
  }
  RunControl one, two;  // each face writes only its own mark
  one.threads = 1;
  two.threads = 2;
  const TriMesh noisy = test::add_noise(clean, 0.1, 71);
  auto a = denoise_adaptive(noisy, {}, one), b = denoise_adaptive(noisy, {}, two);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a.value().mesh.positions, b.value().mesh.positions);
}

}  // namespace
}  // namespace md
