// Every method: selectable by name, reduces noise, honours cancel and progress, gives the
// same result for 1 and 2 threads, and carries the §5 saliency of its output.
#include <gtest/gtest.h>

#include <atomic>

#include "denoise/methods.h"
#include "eval/metrics.h"
#include "helpers.h"
#include "mesh/adjacency.h"

namespace md {
namespace {

TEST(Methods, NamesRoundTrip) {
  EXPECT_EQ(all_methods().size(), 8u);
  for (Method m : all_methods()) EXPECT_EQ(method_from_name(method_name(m)), m);
  EXPECT_FALSE(method_from_name("median"));
  EXPECT_EQ(method_from_name("bilateral-normal"), Method::kBilateralNormal);
}

TEST(Methods, EachRemovesRoughnessAndOnlyLaplacianShrinksAndRoundsEdges) {
  const TriMesh clean = test::subdivided_octahedron(4);
  const TriMesh noisy = test::add_noise(clean, 0.2, 21);
  const QualityFigures before = evaluate_quality(noisy, clean);
  for (Method m : all_methods()) {
    MethodOptions o;
    o.method = m;
    auto r = denoise(noisy, o);
    ASSERT_TRUE(r.ok()) << method_name(m) << ": " << r.status().message();
    const QualityFigures after = evaluate_quality(r.value().mesh, clean);
    std::printf("%-17s Ea %.2f -> %.2f  roughness %.2f -> %.2f  volume %+.2f %%\n", method_name(m), before.ea_deg,
                after.ea_deg, before.noncrease_mae_deg, after.noncrease_mae_deg, after.volume_change_pct);
    EXPECT_LT(after.noncrease_mae_deg, 0.5 * before.noncrease_mae_deg) << method_name(m);  // noise on flat parts
    EXPECT_EQ(r.value().saliency.classes.size(), clean.vertex_count()) << method_name(m);
    EXPECT_EQ(r.value().mesh.triangles, clean.triangles) << method_name(m);
    if (m == Method::kLaplacian) {
      // Uniform smoothing rounds the octahedron's edges and shrinks it: worse normals overall.
      EXPECT_GT(after.ea_deg, before.ea_deg);
      EXPECT_LT(after.volume_change_pct, -20.0);
    } else {
      EXPECT_LT(after.ea_deg, before.ea_deg) << method_name(m);
      EXPECT_LT(std::abs(after.volume_change_pct), 2.0) << method_name(m);
    }
  }
}

TEST(Methods, CancelProgressAndThreadsAreHonouredByEvery) {
  const TriMesh noisy = test::add_noise(test::grid_cube(20), 0.2, 22);  // 2402 vertices: parallel path
  for (Method m : all_methods()) {
    MethodOptions o;
    o.method = m;
    std::atomic<bool> cancel{false};
    int reports = 0;
    RunControl control;
    control.cancel = &cancel;
    control.on_progress = [&](const Progress&) {
      if (++reports == 2) cancel = true;
    };
    EXPECT_EQ(denoise(noisy, o, control).status().code(), StatusCode::kCancelled) << method_name(m);
    EXPECT_LE(reports, 3) << method_name(m);
    RunControl one, two;
    one.threads = 1;
    two.threads = 2;
    auto a = denoise(noisy, o, one), b = denoise(noisy, o, two);
    ASSERT_TRUE(a.ok() && b.ok()) << method_name(m);
    EXPECT_EQ(a.value().mesh.positions, b.value().mesh.positions) << method_name(m);
  }
}

TEST(Methods, BoundaryVerticesStayFixedInEvery) {
  TriMesh open = test::add_noise(test::subdivided_octahedron(3), 0.1, 23);
  open.triangles.erase(open.triangles.begin(), open.triangles.begin() + 4);  // a hole
  const Adjacency adj = build_adjacency(open);
  for (Method m : all_methods()) {
    MethodOptions o;
    o.method = m;
    auto r = denoise(open, o);
    ASSERT_TRUE(r.ok()) << method_name(m);
    int fixed = 0;
    for (std::size_t v = 0; v < open.vertex_count(); ++v) {
      if (!adj.fixed[v]) continue;
      ++fixed;
      EXPECT_EQ(r.value().mesh.positions[v], open.positions[v]) << method_name(m) << " vertex " << v;
    }
    EXPECT_GE(fixed, 4);
  }
}

}  // namespace
}  // namespace md
