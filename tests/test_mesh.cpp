// Mesh model: CSR adjacency, validation with clear errors, welding.
#include <gtest/gtest.h>

#include <cmath>

#include "helpers.h"
#include "mesh/adjacency.h"
#include "mesh/shapes.h"
#include "mesh/weld.h"
#include "util/parallel.h"

namespace md {
namespace {

TEST(Adjacency, OctahedronDegreesAndSortedUniqueNeighbours) {
  const TriMesh m = test::subdivided_octahedron(0);
  const Adjacency adj = build_adjacency(m);
  ASSERT_EQ(adj.vertex_count(), 6u);
  EXPECT_EQ(adj.neighbors.size(), 24u);  // 12 edges, both directions
  for (uint32_t v = 0; v < 6; ++v) {
    EXPECT_EQ(adj.face_offsets[v + 1] - adj.face_offsets[v], 4u);
    EXPECT_EQ(adj.neighbor_offsets[v + 1] - adj.neighbor_offsets[v], 4u);
    for (uint32_t s = adj.neighbor_offsets[v] + 1; s < adj.neighbor_offsets[v + 1]; ++s)
      EXPECT_LT(adj.neighbors[s - 1], adj.neighbors[s]);
    EXPECT_EQ(adj.fixed[v], 0);
    for (uint32_t s = adj.face_offsets[v]; s < adj.face_offsets[v + 1]; ++s)
      EXPECT_EQ(m.triangles[adj.face_ids[s]][adj.face_corners[s]], v);
  }
  for (uint32_t c : adj.edge_face_count) EXPECT_EQ(c, 2u);
}

// A face with a repeated index is listed once per corner the vertex holds, each slot naming its corner.
TEST(Adjacency, RepeatedIndexFaceHasASlotPerCorner) {
  TriMesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}};
  m.triangles = {{1, 0, 0}};
  const Adjacency adj = build_adjacency(m);
  ASSERT_EQ(adj.face_offsets[1] - adj.face_offsets[0], 2u);
  EXPECT_EQ(adj.face_corners[adj.face_offsets[0]], 1);
  EXPECT_EQ(adj.face_corners[adj.face_offsets[0] + 1], 2);
  EXPECT_EQ(adj.face_corners[adj.face_offsets[1]], 0);
}

TEST(Adjacency, OpenAndNonManifoldEdgesFixTheirVertices) {
  TriMesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}};
  m.triangles = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};  // edge 0-1 has three faces
  MeshReport r;
  ASSERT_TRUE(validate_mesh(m, &r).ok());
  EXPECT_EQ(r.nonmanifold_edges, 1u);
  EXPECT_EQ(r.boundary_edges, 6u);
  const Adjacency adj = build_adjacency(m);
  for (uint32_t v = 0; v < 5; ++v) EXPECT_EQ(adj.fixed[v], 1);
}

// The neighbour and edge passes run in parallel above 2048 vertices: the same arrays for any
// thread count, on a mesh with repeated-index faces and an open, non-manifold part.
TEST(Adjacency, SameForOneAndTwoThreads) {
  TriMesh m = test::grid_cube(30);  // 5402 vertices
  const uint32_t n = static_cast<uint32_t>(m.positions.size());
  m.triangles.push_back({0, 0, 1});
  m.triangles.push_back({0, 1, n - 1});
  const Adjacency one = build_adjacency(m, 1), two = build_adjacency(m, 2);
  ASSERT_GT(one.vertex_count(), 2048u);
  EXPECT_EQ(one.face_offsets, two.face_offsets);
  EXPECT_EQ(one.face_ids, two.face_ids);
  EXPECT_EQ(one.face_corners, two.face_corners);
  EXPECT_EQ(one.neighbor_offsets, two.neighbor_offsets);
  EXPECT_EQ(one.neighbors, two.neighbors);
  EXPECT_EQ(one.edge_face_count, two.edge_face_count);
  EXPECT_EQ(one.fixed, two.fixed);
  EXPECT_EQ(one.fixed[0], 1);  // edge 0-1 now has three faces
  EXPECT_EQ(one.fixed[n / 2], 0);
}

TEST(Parallel, SumIsTheSameToTheLastBitForAnyThreadCount) {
  // Terms of mixed magnitude, so that a different summation order would change the last bits.
  const std::size_t count = 100003;  // 98 blocks, the last one partial
  const auto term = [](std::size_t i) {
    return 1.0 / (1.0 + static_cast<double>(i % 977)) + 1e6 * (i % 3 == 0);
  };
  const double one = parallel_sum(count, 1, term), two = parallel_sum(count, 2, term);
  EXPECT_EQ(one, two);
  double expected = 0.0;
  for (std::size_t i = 0; i < count; ++i) expected += term(i);
  EXPECT_NEAR(one, expected, 1e-9 * expected);
  EXPECT_EQ(parallel_sum(0, 2, term), 0.0);
}

TEST(Validate, RefusesNanOutOfRangeAndEmptyWithMessages) {
  TriMesh m = test::subdivided_octahedron(0);
  m.positions[3].y() = NAN;
  Status s = validate_mesh(m);
  EXPECT_EQ(s.code(), StatusCode::kInvalidInput);
  EXPECT_NE(s.message().find("vertex 3"), std::string::npos) << s.message();

  m = test::subdivided_octahedron(0);
  m.triangles[5][1] = 6;
  s = validate_mesh(m);
  EXPECT_EQ(s.code(), StatusCode::kInvalidInput);
  EXPECT_NE(s.message().find("triangle 5"), std::string::npos) << s.message();

  m.triangles.clear();
  EXPECT_EQ(validate_mesh(m).code(), StatusCode::kUnprocessable);
}

TEST(Validate, CountsDegenerateFacesAndIsolatedVertices) {
  TriMesh m = test::subdivided_octahedron(0);
  m.positions.push_back({5, 5, 5});  // isolated
  m.positions.push_back({1, 0, 0});  // duplicate of vertex 0
  m.triangles.push_back({0, 7, 2});  // zero area: 0 and 7 coincide
  MeshReport r;
  ASSERT_TRUE(validate_mesh(m, &r).ok());
  EXPECT_EQ(r.isolated_vertices, 1u);
  EXPECT_EQ(r.degenerate_faces, 1u);
}

TEST(Weld, MergesExactDuplicatesInFirstAppearanceOrder) {
  TriMesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  m.triangles = {{0, 1, 2}, {3, 5, 4}};
  const WeldedMesh w = weld_by_position(m);
  ASSERT_EQ(w.mesh.vertex_count(), 4u);
  EXPECT_EQ(w.to_welded, (std::vector<uint32_t>{0, 1, 2, 1, 2, 3}));
  EXPECT_EQ(w.mesh.triangles[1], (Triangle{1, 3, 2}));
  const WeldedMesh same = weld_by_position(test::grid_cube(3));
  EXPECT_EQ(same.mesh.positions, test::grid_cube(3).positions);  // nothing to weld: unchanged
}

TEST(Geometry, CubeVolumeAndMeanEdge) {
  const TriMesh cube = test::grid_cube(4);
  EXPECT_NEAR(signed_volume(cube), 8.0, 1e-12);
  EXPECT_NEAR(bounding_box_diagonal(cube.positions), 2.0 * std::sqrt(3.0), 1e-12);
  EXPECT_GT(mean_edge_length(cube), 0.5);
  EXPECT_LT(mean_edge_length(cube), 0.5 * std::sqrt(2.0));
}

// One round on the octahedron: an old vertex of valence 4 keeps 1 - 4 beta of itself (beta =
// 31/256) and its opposite neighbours cancel; an edge point is 3/8 of its ends, 1/8 of the two
// opposite vertices (here opposite each other); the result is closed and outward.
TEST(LoopSubdivision, OctahedronFollowsLoopsWeights) {
  const TriMesh octahedron = shapes::subdivided_octahedron(0);
  const TriMesh once = shapes::loop_subdivided(octahedron, 1);
  ASSERT_EQ(once.vertex_count(), 6u + 12u);
  ASSERT_EQ(once.face_count(), 32u);
  EXPECT_NEAR((once.positions[0] - Vec3(132.0 / 256.0, 0, 0)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((once.positions[6] - Vec3(0.375, 0.375, 0)).norm(), 0.0, 1e-15);  // edge (0, 2), first
  MeshReport report;
  ASSERT_TRUE(validate_mesh(once, &report).ok());
  EXPECT_EQ(report.boundary_edges, 0u);
  EXPECT_GT(signed_volume(once), 0.0);
  EXPECT_LT(signed_volume(once), signed_volume(octahedron));  // Loop shrinks a convex shape
  const TriMesh thrice = shapes::loop_subdivided(octahedron, 3);
  EXPECT_EQ(thrice.face_count(), 8u * 64u);
  EXPECT_EQ(thrice.vertex_count(), thrice.face_count() / 2 + 2);  // closed, genus 0
}

// An open square of two triangles: the boundary follows 1/8 3/4 1/8, nothing leaves the plane.
TEST(LoopSubdivision, OpenMeshKeepsItsBoundaryRuleAndPlane) {
  TriMesh square;
  square.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  square.triangles = {{0, 1, 2}, {0, 2, 3}};
  const TriMesh once = shapes::loop_subdivided(square, 1);
  ASSERT_EQ(once.vertex_count(), 4u + 5u);
  EXPECT_NEAR((once.positions[0] - Vec3(0.125, 0.125, 0)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((once.positions[1] - Vec3(0.875, 0.125, 0)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((once.positions[4] - Vec3(0.5, 0, 0)).norm(), 0.0, 1e-15);    // edge (0, 1): a midpoint
  EXPECT_NEAR((once.positions[5] - Vec3(0.5, 0.5, 0)).norm(), 0.0, 1e-15);  // (0, 2): interior
  for (const Vec3& p : shapes::loop_subdivided(square, 3).positions) EXPECT_EQ(p.z(), 0.0);
}

}  // namespace
}  // namespace md
