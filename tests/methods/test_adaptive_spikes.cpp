// The adaptive method's spike pass (denoise/adaptive_spikes.h), against what it must take back
// (spikes among other spikes, on curved sheets, in pairs) and what it must leave (features, a
// structure larger than a pair).
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <vector>

#include "denoise/adaptive.h"
#include "denoise/adaptive_spikes.h"
#include "eval/feature_accuracy.h"
#include "eval/surface_distance.h"
#include "helpers.h"
#include "mesh/adjacency.h"
#include "mesh/shapes.h"
#include "methods/adaptive_test_helpers.h"

namespace md {
namespace {

// The spike pass on `mesh` in its own noise estimate, as denoise_adaptive runs it (its floor a
// millionth of the edge), or with the estimate held at the input's.
TriMesh without_spikes(const TriMesh& mesh, int threads = 1, bool hold_the_estimate = false) {
  const Adjacency adj = build_adjacency(mesh);
  const double noise = estimate_normal_noise(mesh, adj);
  TriMesh out = mesh;
  RunControl control;
  control.threads = threads;
  adaptive::remove_spikes(out, adj, {noise, hold_the_estimate ? noise : 1e-6 * mean_edge_length(mesh), true},
                          control);
  return out;
}

struct SpikeCount {
  std::size_t spikes = 0, taken_back = 0, others_moved = 0;
};

// Of the vertices `spiky` moved from `before`: how many end off `surface` by less than 0.3 of
// their height (a move along a normal tilted by the noise leaves a spike displaced along the
// surface, which does not count). And how many of the others moved.
SpikeCount count_spikes(const TriMesh& before, const TriMesh& spiky, const TriMesh& out,
                        const TriMesh& surface) {
  const SurfaceDistance distance(surface);
  SpikeCount c;
  for (std::size_t v = 0; v < before.vertex_count(); ++v) {
    const double height = (spiky.positions[v] - before.positions[v]).norm();
    if (height == 0.0) {
      c.others_moved += out.positions[v] != spiky.positions[v];
      continue;
    }
    ++c.spikes;
    c.taken_back += distance.distance(out.positions[v]) < 0.3 * height;
  }
  return c;
}

// On a torus at 10 % spikes of one edge, a 2-ring holds two spikes on average and the 1-ring
// bends with the surface: the 1-ring's plane test alone found 20-30 % of the spikes (39-65 of
// about 200 on 16 of 20 draws of bench/robustness). The robust quadric through the 2-ring finds
// most (78-95 % over these seeds, the rest in clusters), and moves no other vertex; the result
// is the same on one thread as on two.
TEST(AdaptiveSpikes, FindsSpikesOnACurvedSheetAmongOtherSpikes) {
  const TriMesh clean = test::torus(1.0, 0.4, 64, 32);
  SpikeCount all;
  for (uint32_t seed = 60; seed < 65; ++seed) {
    const TriMesh spiky = shapes::add_spikes(clean, 0.1, 1.0, seed);
    const TriMesh out = without_spikes(spiky);
    const SpikeCount c = count_spikes(clean, spiky, out, clean);
    std::printf("torus, seed %u: %zu of %zu spikes taken back\n", seed, c.taken_back, c.spikes);
    EXPECT_GT(c.taken_back, 0.7 * static_cast<double>(c.spikes)) << "seed " << seed;
    EXPECT_EQ(c.others_moved, 0u) << "seed " << seed;
    EXPECT_EQ(without_spikes(spiky, 2).positions, out.positions) << "seed " << seed;
    all.spikes += c.spikes;
    all.taken_back += c.taken_back;
  }
  EXPECT_GT(all.taken_back, 0.8 * static_cast<double>(all.spikes));
}

// Spikes inflate the noise estimate they are measured in: on the torus with Gaussian noise of
// 0.05 and 10 % spikes of half an edge, the estimate is about 3 times the Gaussian part, and
// many spikes stand below the quadric test's 6 of its deviations. The search again in the
// estimate without the spikes found takes them back (88 % against 64 % with the estimate held at
// the input's, over these seeds).
TEST(AdaptiveSpikes, SearchesAgainInTheNoiseWithoutTheSpikesFound) {
  const TriMesh clean = test::torus(1.0, 0.4, 64, 32);
  SpikeCount again, once;
  for (uint32_t seed = 60; seed < 63; ++seed) {
    const TriMesh noisy = test::add_noise(clean, 0.05, seed);
    const TriMesh spiky = shapes::add_spikes(noisy, 0.1, 0.5, seed + 10);
    const SpikeCount a = count_spikes(noisy, spiky, without_spikes(spiky), clean),
                     o = count_spikes(noisy, spiky, without_spikes(spiky, 1, true), clean);
    std::printf("torus, seed %u: %zu of %zu spikes taken back, %zu in the input's noise alone\n", seed,
                a.taken_back, a.spikes, o.taken_back);
    again.spikes += a.spikes;
    again.taken_back += a.taken_back;
    once.taken_back += o.taken_back;
  }
  EXPECT_GT(again.taken_back, 0.8 * static_cast<double>(again.spikes));
  EXPECT_GT(again.taken_back, once.taken_back + again.spikes / 5);
}

// The pass is the longest step before the first round (0.85 s of about 1.8 at 1M triangles,
// bench/cancel), so it looks at a cancel between its passes: cancelled before it starts, it moves
// no spike.
TEST(AdaptiveSpikes, MovesNothingOnceCancelled) {
  const TriMesh spiky = shapes::add_spikes(test::torus(1.0, 0.4, 64, 32), 0.1, 1.0, 60);
  const Adjacency adj = build_adjacency(spiky);
  const double noise = estimate_normal_noise(spiky, adj);
  std::atomic<bool> cancel{true};
  RunControl control;
  control.cancel = &cancel;
  const adaptive::SpikeNoise measured{noise, 1e-6 * mean_edge_length(spiky), true};
  TriMesh out = spiky;
  EXPECT_EQ(adaptive::remove_spikes(out, adj, measured, control), 0u);
  EXPECT_EQ(out.positions, spiky.positions);
  cancel = false;
  EXPECT_GT(adaptive::remove_spikes(out, adj, measured, control), 100u);
}

// Vertices of the face z = 1 of the noisy 16 x 16 cube, along +x from its middle.
std::vector<std::size_t> row_from_the_middle(const TriMesh& clean, int count) {
  std::vector<std::size_t> row;
  for (int k = 0; k < count; ++k) {
    const Vec3 at(0.125 * k, 0.0, 1.0);  // one edge of the 16 x 16 grid per step
    std::size_t nearest = 0;
    for (std::size_t i = 0; i < clean.vertex_count(); ++i)
      if ((clean.positions[i] - at).norm() < (clean.positions[nearest] - at).norm()) nearest = i;
    row.push_back(nearest);
  }
  return row;
}

// Two neighbouring spikes off to the same side each sit off the other's quadric with it; each
// finds the other so, and both are taken back. Three in a row are a structure, as a crease line
// is, and stay.
TEST(AdaptiveSpikes, TakesBackAPairOfSpikesAndLeavesARowOfThree) {
  const TriMesh clean = test::grid_cube(16);
  const double noise = test::normal_part_of_noise(clean, 0.1);
  for (const int count : {2, 3}) {
    TriMesh noisy = test::add_noise(clean, 0.1, 44);
    const std::vector<std::size_t> row = row_from_the_middle(clean, count);
    for (std::size_t v : row) noisy.positions[v].z() += 10.0 * noise;
    const TriMesh out = without_spikes(noisy);
    for (std::size_t v : row) {
      const double off = (out.positions[v].z() - 1.0) / noise;
      std::printf("%d in a row: vertex %zu ends %.2f deviations off the face\n", count, v, off);
      if (count == 2)
        EXPECT_LT(std::abs(off), 3.0) << v;
      else
        EXPECT_GT(off, 7.0) << v;
    }
  }
}

// A quadric cannot follow two sides of a crease or the three of a corner: it bends to follow
// the 1-ring (by 37-49 degrees at a cube's corner) and the vertex on the feature then stands off
// it alone, as a spike would. Such vertices are no spikes: at noise 0.1 none moves, on the cube,
// the octahedron and the cube with a corner cut, over 20 draws each.
TEST(AdaptiveSpikes, MovesNoCreaseOrCornerVertexOfGaussianNoisyShapes) {
  const TriMesh shapes[] = {test::grid_cube(16), test::subdivided_octahedron(4),
                            shapes::cut_corner_cube(16, 2.0)};
  for (const TriMesh& clean : shapes) {
    const std::vector<FeatureClass> classes = dihedral_classes(clean, 30.0);
    std::size_t moved = 0, on_features = 0;
    for (uint32_t seed = 100; seed < 120; ++seed) {
      const TriMesh noisy = test::add_noise(clean, 0.1, seed);
      const TriMesh out = without_spikes(noisy);
      for (std::size_t v = 0; v < clean.vertex_count(); ++v) {
        if (out.positions[v] == noisy.positions[v]) continue;
        ++moved;
        on_features += classes[v] == FeatureClass::kCrease || classes[v] == FeatureClass::kCorner;
      }
    }
    std::printf("%zu vertices: %zu moved over 20 draws, %zu of them on a feature\n", clean.vertex_count(),
                moved, on_features);
    EXPECT_EQ(on_features, 0u) << clean.vertex_count() << " vertices";
  }
}

}  // namespace
}  // namespace md
