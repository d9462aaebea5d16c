// The pipeline's renumbering for locality (pipeline/spatial_order.h): a mesh in a scanner's order
// is denoised in a spatial order and its results come back in its own; a mesh in a good order
// already is left as it is.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "denoise/method_registry.h"
#include "helpers.h"
#include "pipeline/denoise_document.h"
#include "pipeline/spatial_order.h"

namespace md {
namespace {

// `mesh` with its vertices in a random order; `to[v]` is where vertex v went.
TriMesh shuffled(const TriMesh& mesh, std::vector<uint32_t>& to) {
  to.resize(mesh.vertex_count());
  for (uint32_t v = 0; v < to.size(); ++v) to[v] = v;
  std::shuffle(to.begin(), to.end(), std::mt19937(5));
  TriMesh out;
  out.positions.resize(mesh.vertex_count());
  for (std::size_t v = 0; v < to.size(); ++v) out.positions[to[v]] = mesh.positions[v];
  for (const Triangle& t : mesh.triangles) out.triangles.push_back({to[t[0]], to[t[1]], to[t[2]]});
  return out;
}

WeldedMesh unwelded(const TriMesh& mesh) {
  WeldedMesh w{mesh, std::vector<uint32_t>(mesh.vertex_count())};
  for (uint32_t v = 0; v < w.to_welded.size(); ++v) w.to_welded[v] = v;
  return w;
}

TEST(SpatialOrder, AShuffledMeshIsSortedAndMapsBackToItsOwnVertices) {
  std::vector<uint32_t> to;
  // 38k vertices: shuffled, a mean index distance along edges of about 13,000 (sorted above 4096)
  const TriMesh mesh = shuffled(test::add_noise(test::grid_cube(80), 0.2, 3), to);
  WeldedMesh w = unwelded(mesh);
  sort_spatially(w);
  EXPECT_NE(w.mesh.positions, mesh.positions) << "a shuffled mesh was not renumbered";
  // Every file vertex finds its own position, and every triangle is still there, same winding.
  EXPECT_EQ(scatter_to_original(w.mesh.positions, w.to_welded), mesh.positions);
  std::vector<Triangle> before, after;
  for (const Triangle& t : mesh.triangles)
    before.push_back({w.to_welded[t[0]], w.to_welded[t[1]], w.to_welded[t[2]]});
  after = w.mesh.triangles;
  std::sort(before.begin(), before.end());
  std::sort(after.begin(), after.end());
  EXPECT_EQ(before, after);
}

TEST(SpatialOrder, AMeshInAGoodOrderIsLeftAsItIs) {
  const TriMesh mesh = test::add_noise(test::grid_cube(40), 0.2, 3);
  WeldedMesh w = unwelded(mesh);
  sort_spatially(w);
  EXPECT_EQ(w.mesh.positions, mesh.positions);
  EXPECT_EQ(w.mesh.triangles, mesh.triangles);
}

// The same mesh in two orders denoises to the same surface (to round-off) with the same classes.
TEST(SpatialOrder, TheResultDoesNotDependOnTheFilesVertexOrder) {
  const TriMesh mesh = test::add_noise(test::grid_cube(64), 0.2, 9);  // 25k vertices: sorted when shuffled
  std::vector<uint32_t> to;
  MeshDocument in_order, scanned;
  in_order.parts.push_back(mesh);
  scanned.parts.push_back(shuffled(mesh, to));
  for (const char* method : {"ntf", "adaptive"}) {
    SCOPED_TRACE(method);
    const MethodRequest request = method_request(method, {{"iterations", 8}}).value();
    const DocumentResult a = denoise_document(in_order, request, {}).value();
    const DocumentResult b = denoise_document(scanned, request, {}).value();
    double worst = 0;
    std::size_t same_class = 0;
    for (std::size_t v = 0; v < mesh.vertex_count(); ++v) {
      worst = std::max(worst, (a.outputs[0].positions[v] - b.outputs[0].positions[to[v]]).norm());
      same_class += a.outputs[0].saliency.classes[v] == b.outputs[0].saliency.classes[to[v]];
    }
    EXPECT_LT(worst, 1e-9) << "the cube's diagonal is 3.5";
    EXPECT_EQ(same_class, mesh.vertex_count());
  }
}

}  // namespace
}  // namespace md
