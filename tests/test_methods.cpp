// Every method of the table: selectable by name, reduces noise, honours cancel and progress,
// gives the same result for 1 and 2 threads, carries the §5 saliency of its output, and runs
// with each parameter at either end of its range. A method added to core/denoise/methods/ is
// tested by these without a line here.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <functional>
#include <map>
#include <set>

#include "denoise/adaptive.h"
#include "denoise/face_ops.h"
#include "denoise/method_registry.h"
#include "denoise/methods.h"
#include "denoise/ntf.h"
#include "eval/metrics.h"
#include "helpers.h"
#include "mesh/adjacency.h"

namespace md {
namespace {

TEST(Methods, NamesRoundTrip) {
  for (const char* name :
       {"ntf", "laplacian", "taubin", "amcf", "fnf", "bilateral-normal", "guided-normal", "adaptive"})
    EXPECT_NE(find_method(name), nullptr) << name;
  for (const MethodSpec* m : all_methods()) EXPECT_EQ(find_method(m->name), m);
  EXPECT_EQ(find_method("median"), nullptr);
  EXPECT_EQ(default_method().name, "adaptive");
}

TEST(Methods, EachRemovesRoughnessAndOnlyLaplacianShrinksAndRoundsEdges) {
  const TriMesh clean = test::subdivided_octahedron(4);
  const TriMesh noisy = test::add_noise(clean, 0.2, 21);
  const QualityFigures before = evaluate_quality(noisy, clean);
  for (const MethodSpec* spec : all_methods()) {
    const MethodRequest o{spec, default_params(*spec)};
    const char* m = spec->name.c_str();
    auto r = denoise(noisy, o);
    ASSERT_TRUE(r.ok()) << m << ": " << r.status().message();
    const QualityFigures after = evaluate_quality(r.value().mesh, clean);
    std::printf("%-17s Ea %.2f -> %.2f  roughness %.2f -> %.2f  volume %+.2f %%\n", m, before.ea_deg,
                after.ea_deg, before.noncrease_mae_deg, after.noncrease_mae_deg, after.volume_change_pct);
    EXPECT_LT(after.noncrease_mae_deg, 0.5 * before.noncrease_mae_deg) << m;  // noise on flat parts
    EXPECT_EQ(r.value().saliency.classes.size(), clean.vertex_count()) << m;
    EXPECT_EQ(r.value().mesh.triangles, clean.triangles) << m;
    if (spec->name == "laplacian") {
      // Uniform smoothing rounds the octahedron's edges and shrinks it: worse normals overall.
      EXPECT_GT(after.ea_deg, before.ea_deg);
      EXPECT_LT(after.volume_change_pct, -20.0);
    } else {
      EXPECT_LT(after.ea_deg, before.ea_deg) << m;
      EXPECT_LT(std::abs(after.volume_change_pct), 2.0) << m;
    }
  }
}

TEST(Methods, CancelProgressAndThreadsAreHonouredByEvery) {
  const TriMesh noisy = test::add_noise(test::grid_cube(20), 0.2, 22);  // 2402 vertices: parallel path
  for (const MethodSpec* spec : all_methods()) {
    const MethodRequest o{spec, default_params(*spec)};
    const char* m = spec->name.c_str();
    std::atomic<bool> cancel{false};
    int reports = 0;
    RunControl control;
    control.cancel = &cancel;
    control.on_progress = [&](const Progress&) {
      if (++reports == 2) cancel = true;
    };
    EXPECT_EQ(denoise(noisy, o, control).status().code(), StatusCode::kCancelled) << m;
    EXPECT_LE(reports, 3) << m;
    reports = 0;  // raised before the run: it ends before its first report
    EXPECT_EQ(denoise(noisy, o, control).status().code(), StatusCode::kCancelled) << m;
    EXPECT_EQ(reports, 0) << m;
    RunControl one, two;
    one.threads = 1;
    two.threads = 2;
    auto a = denoise(noisy, o, one), b = denoise(noisy, o, two);
    ASSERT_TRUE(a.ok() && b.ok()) << m;
    EXPECT_EQ(a.value().mesh.positions, b.value().mesh.positions) << m;
  }
}

// Boundary vertices stay where they are (ALGORITHM.md section 7, and the published methods), but
// in adaptive, which moves those on a smooth stretch of the border (its own tests, Adaptive.*Boundary*).
TEST(Methods, BoundaryVerticesStayFixedInEveryMethodButAdaptive) {
  TriMesh open = test::add_noise(test::subdivided_octahedron(3), 0.1, 23);
  open.triangles.erase(open.triangles.begin(), open.triangles.begin() + 4);  // a hole
  const Adjacency adj = build_adjacency(open);
  for (const MethodSpec* spec : all_methods()) {
    if (spec->name == "adaptive") continue;
    const MethodRequest o{spec, default_params(*spec)};
    const char* m = spec->name.c_str();
    auto r = denoise(open, o);
    ASSERT_TRUE(r.ok()) << m;
    int fixed = 0;
    for (std::size_t v = 0; v < open.vertex_count(); ++v) {
      if (!adj.fixed[v]) continue;
      ++fixed;
      EXPECT_EQ(r.value().mesh.positions[v], open.positions[v]) << m << " vertex " << v;
    }
    EXPECT_GE(fixed, 4);
  }
}

// The bilateral pass computes each pair's weight once and reads it from both sides through the
// twins: every slot's twin names the face back, and the twin of the twin is the slot itself.
TEST(FaceRing, EachSlotsTwinIsTheSameFacePairSeenFromTheOtherFace) {
  for (const TriMesh& mesh : {test::subdivided_octahedron(2), test::grid_cube(3)}) {
    const FaceRing ring = build_face_ring(mesh, build_adjacency(mesh));
    ASSERT_EQ(ring.twins.size(), ring.faces.size());
    for (uint32_t f = 0; f + 1 < ring.offsets.size(); ++f) {
      for (uint32_t s = ring.offsets[f]; s < ring.offsets[f + 1]; ++s) {
        const uint32_t h = ring.faces[s], twin = ring.twins[s];
        ASSERT_GE(twin, ring.offsets[h]);
        ASSERT_LT(twin, ring.offsets[h + 1]);
        EXPECT_EQ(ring.faces[twin], f);
        EXPECT_EQ(ring.twins[twin], s);
      }
    }
  }
}

// With the normals held fixed, one vertex update moves each free vertex by the mean over its
// faces of n_f (n_f . (c_f - V)) (Sun et al. 2007), computed here face by face from the
// centroids; the pass reads each face's plane (normal, n_f . c_f) instead.
TEST(VertexUpdate, MovesEachVertexByTheMeanOfItsFacesPlaneOffsets) {
  const TriMesh before = test::add_noise(test::grid_cube(4), 0.2, 7);
  const Adjacency adj = build_adjacency(before);
  FaceGeometry g;
  compute_face_geometry(before, 1, g);
  std::vector<Vec3> normals = g.normals;
  for (std::size_t f = 0; f < normals.size(); ++f)  // fixed, not the faces' own
    normals[f] = (normals[f] + Vec3(0.1, -0.2, 0.3) * static_cast<double>(f % 3)).normalized();
  TriMesh after = before;
  VertexUpdateBuffers buffers;
  vertex_update_from_normals(after, adj, adj.fixed, normals, 2, buffers);
  for (std::size_t v = 0; v < before.vertex_count(); ++v) {
    Vec3 delta = Vec3::Zero();
    const uint32_t b = adj.face_offsets[v], e = adj.face_offsets[v + 1];
    for (uint32_t s = b; s < e; ++s) {
      const uint32_t f = adj.face_ids[s];
      delta += normals[f] * normals[f].dot(g.centroids[f] - before.positions[v]);
    }
    const Vec3 expected = before.positions[v] + delta / static_cast<double>(e - b);
    EXPECT_LT((after.positions[v] - expected).norm(), 1e-14) << v;
  }
}

// The weight of a pair of faces is computed once and written to both of its slots; a ring
// without twins computes it from each side. The two agree bit for bit, for 1 and 2 threads.
TEST(BilateralPass, EachPairWeightOnceGivesWhatEachSideComputes) {
  const TriMesh mesh = test::add_noise(test::grid_cube(6), 0.3, 3);
  const FaceRing ring = build_face_ring(mesh, build_adjacency(mesh));
  FaceRing one_sided = ring;
  one_sided.twins.clear();
  FaceGeometry g;
  compute_face_geometry(mesh, 1, g);
  BilateralBuffers buffers;
  auto filtered = [&](const FaceRing& r, int threads) {
    std::vector<Vec3> out(g.normals.size());
    bilateral_normal_pass(r, g, g.normals, {1.0, 0.35}, threads, g.normals, out, buffers);
    return out;
  };
  const std::vector<Vec3> once = filtered(ring, 1), each_side = filtered(one_sided, 1),
                          two_threads = filtered(ring, 2);
  EXPECT_EQ(once, each_side);
  EXPECT_EQ(once, two_threads);
  EXPECT_NE(once, g.normals);  // the pass did filter
}

// A pair whose normals differ by more than the kernel's limit gives nothing: on a clean cube the
// faces see only their own side, whose normals are theirs, so every normal stays; the Gaussian
// alone tilts the faces along the edges towards the next side.
TEST(BilateralPass, APairBeyondTheNormalLimitGivesNothing) {
  const TriMesh mesh = test::grid_cube(6);
  const FaceRing ring = build_face_ring(mesh, build_adjacency(mesh));
  FaceGeometry g;
  compute_face_geometry(mesh, 1, g);
  BilateralBuffers buffers;
  auto largest_tilt = [&](const BilateralKernel& kernel) {
    std::vector<Vec3> out(g.normals.size());
    bilateral_normal_pass(ring, g, g.normals, kernel, 1, g.normals, out, buffers);
    double tilt = 0.0;
    for (std::size_t f = 0; f < out.size(); ++f) tilt = std::max(tilt, (out[f] - g.normals[f]).norm());
    return tilt;
  };
  const double unit = mean_adjacent_centroid_distance(mesh, ring, g);
  EXPECT_LT(largest_tilt({unit, 0.35, 1.0}), 1e-12);  // the cube's sides differ by sqrt(2)
  EXPECT_GT(largest_tilt({unit, 0.35}), 1e-6);
}

// A face on a plane takes nothing from a neighbour beyond the plane limit, though the pair is
// within the kernel's own limit: on a cube whose one side has a vertex lifted (its six faces
// tilted by 22-29 degrees), the flat faces beside the bump keep their normals exactly, where the
// Gaussian alone tilts them towards it; the bump's own faces, whose ring disagrees with them,
// are not on a plane.
TEST(BilateralPass, AFaceOnAPlaneTakesNothingBeyondThePlaneLimit) {
  TriMesh mesh = test::grid_cube(8);
  const Adjacency adj = build_adjacency(mesh);
  const FaceRing ring = build_face_ring(mesh, adj);
  uint32_t lifted = 0;  // the vertex nearest the middle of the side z = 1
  for (uint32_t v = 0; v < mesh.vertex_count(); ++v)
    if ((mesh.positions[v] - Vec3(0, 0, 1)).norm() < (mesh.positions[lifted] - Vec3(0, 0, 1)).norm())
      lifted = v;
  mesh.positions[lifted].z() += 0.1;  // a grid step is 0.25
  FaceGeometry g;
  compute_face_geometry(mesh, 1, g);
  std::vector<double> agreement;
  ring_agreement(ring, g.normals, 0.2, 1, agreement);
  std::vector<uint8_t> on_plane;
  mark_faces_on_plane(agreement, 0.75, 1, on_plane);
  for (uint32_t s = adj.face_offsets[lifted]; s < adj.face_offsets[lifted + 1]; ++s)
    EXPECT_EQ(on_plane[adj.face_ids[s]], 0) << "face " << adj.face_ids[s] << " of the bump";
  BilateralBuffers buffers;
  auto largest_tilt_on_plane = [&](const BilateralKernel& kernel) {
    std::vector<Vec3> out(g.normals.size());
    bilateral_normal_pass(ring, g, g.normals, kernel, 1, g.normals, out, buffers);
    double tilt = 0.0;
    for (std::size_t f = 0; f < out.size(); ++f)
      if (on_plane[f]) tilt = std::max(tilt, (out[f] - g.normals[f]).norm());
    return tilt;
  };
  const double unit = mean_adjacent_centroid_distance(mesh, ring, g);
  EXPECT_GT(largest_tilt_on_plane({unit, 0.35, 1.0}), 1e-3);
  EXPECT_LT(largest_tilt_on_plane({unit, 0.35, 1.0, &on_plane, 0.2}), 1e-12);
}

TEST(MethodTable, EveryEntryIsComplete) {
  int defaults = 0;
  for (const MethodSpec* m : all_methods()) {
    defaults += m->is_default;
    EXPECT_FALSE(m->summary.empty()) << m->name;
    EXPECT_TRUE(m->run) << m->name;
    ASSERT_NE(find_param(*m, "crease_angle"), nullptr)
        << m->name << ": the §5 saliency of its output needs it";
    std::set<std::string> names;
    for (const ParamSpec& p : m->params) {
      EXPECT_TRUE(names.insert(p.name).second) << m->name << " lists " << p.name << " twice";
      EXPECT_TRUE(std::all_of(p.name.begin(), p.name.end(), [](char c) {
        return std::islower(c) || c == '_';
      })) << p.name;
      EXPECT_FALSE(p.description.empty()) << m->name << " " << p.name;
      EXPECT_TRUE(check_param(p, p.default_value).ok())
          << m->name << " " << p.name << ": default out of its range";
    }
    for (const std::string& stage : m->stages) {  // the statistics' "seconds" holds these beside its own
      EXPECT_TRUE(stage != "saliency" && stage != "denoise" && stage != "queued" && stage != "run") << stage;
    }
    if (m->check) {
      EXPECT_TRUE(m->check(default_params(*m)).ok()) << m->name << ": defaults break its own rule";
    }
  }
  EXPECT_EQ(defaults, 1);
}

TEST(MethodTable, ValuesAreParsedCheckedAndRefusedWithTheReason) {
  const MethodSpec& ntf = *find_method("ntf");
  auto ok = resolve_params(
      ntf, std::map<std::string, std::string, std::less<>>{{"iterations", "7"}, {"crease_angle", "25.5"}});
  ASSERT_TRUE(ok.ok()) << ok.status().message();
  EXPECT_EQ(ok.value().at("iterations"), 7);
  EXPECT_EQ(ok.value().at("crease_angle"), 25.5);
  EXPECT_EQ(ok.value().at("tensor_iterations"), 3);  // the default
  auto message = [&](const MethodSpec& m, std::string name, std::string value) {
    auto r = resolve_params(m, std::map<std::string, std::string, std::less<>>{{name, value}});
    EXPECT_FALSE(r.ok()) << name << "=" << value;
    EXPECT_EQ(r.status().code(), StatusCode::kUnprocessable);
    return r.status().message();
  };
  EXPECT_EQ(message(ntf, "iterations", "5000"),
            "parameter iterations must be an integer in [0, 1000], got 5000");
  EXPECT_EQ(message(ntf, "iterations", "2.5"),
            "parameter iterations must be an integer in [0, 1000], got 2.5");
  EXPECT_EQ(message(ntf, "crease_angle", "180"),
            "parameter crease_angle must be a number in (0, 180), got 180");
  EXPECT_EQ(message(ntf, "crease_angle", "nan"), "parameter crease_angle must be a number, got 'nan'");
  EXPECT_EQ(message(ntf, "crease_angle", "1e999"), "parameter crease_angle must be a number, got '1e999'");
  EXPECT_EQ(message(ntf, "crease_angle", "10 "), "parameter crease_angle must be a number, got '10 '");
  EXPECT_NE(message(ntf, "sigma_s", "0.3")
                .find("sigma_s is one of adaptive, bilateral-normal, fnf, guided-normal, not "
                      "of method ntf"),
            std::string::npos);
  EXPECT_NE(message(ntf, "sigma", "1")
                .find("unknown parameter 'sigma' for method ntf; its parameters are crease_angle, "
                      "iterations, tensor_iterations, stop_tolerance"),
            std::string::npos);
  EXPECT_NE(message(*find_method("taubin"), "mu", "-0.1").find("taubin needs mu < -lambda"),
            std::string::npos);
}

// The table runs each method with exactly the options its typed function takes by default.
TEST(MethodTable, DefaultsRunExactlyTheTypedFunctions) {
  const TriMesh noisy = test::add_noise(test::subdivided_octahedron(3), 0.2, 24);
  const std::map<std::string, std::function<StatusOr<DenoiseResult>()>> typed = {
      {"ntf", [&] { return denoise_ntf(noisy, NtfOptions{}, {}); }},
      {"laplacian", [&] { return denoise_laplacian(noisy, LaplacianOptions{}, {}); }},
      {"taubin", [&] { return denoise_taubin(noisy, TaubinOptions{}, {}); }},
      {"amcf", [&] { return denoise_amcf(noisy, AmcfOptions{}, {}); }},
      {"fnf", [&] { return denoise_fnf(noisy, FnfOptions{}, {}); }},
      {"bilateral-normal", [&] { return denoise_bilateral_normal(noisy, BilateralNormalOptions{}, {}); }},
      {"guided-normal", [&] { return denoise_guided_normal(noisy, GuidedNormalOptions{}, {}); }},
      {"adaptive", [&] { return denoise_adaptive(noisy, AdaptiveOptions{}, {}); }},
  };
  for (const MethodSpec* m : all_methods()) {
    if (!typed.count(m->name)) continue;  // a method without a typed function of its own
    auto table = denoise(noisy, *m, default_params(*m));
    auto direct = add_saliency(typed.at(m->name)(), 10.0, {});
    ASSERT_TRUE(table.ok() && direct.ok()) << m->name;
    EXPECT_EQ(table.value().mesh.positions, direct.value().mesh.positions) << m->name;
    EXPECT_EQ(table.value().saliency.classes, direct.value().saliency.classes) << m->name;
  }
}

TEST(MethodTable, EveryParameterAtEitherEndOfItsRangeRuns) {
  const TriMesh noisy = test::add_noise(test::subdivided_octahedron(2), 0.2, 25);
  int runs = 0;
  for (const MethodSpec* m : all_methods())
    for (const ParamSpec& p : m->params)
      for (double end : {p.min, p.max}) {
        const bool exclusive = end == p.min ? p.min_exclusive : p.max_exclusive;
        const double inside = end == p.min ? 1e-6 : -1e-6;
        ParamValues given = {{p.name, exclusive ? end + inside * std::max(1.0, std::abs(end)) : end}};
        auto values = resolve_params(*m, given);
        if (!values.ok()) {  // only the method's own rule may refuse an end of a range
          EXPECT_TRUE(m->check) << m->name << " " << p.name << ": " << values.status().message();
          continue;
        }
        auto r = denoise(noisy, *m, values.value());
        ASSERT_TRUE(r.ok()) << m->name << " " << p.name << "=" << given.begin()->second << ": "
                            << r.status().message();
        for (const Vec3& v : r.value().mesh.positions) ASSERT_TRUE(v.allFinite()) << m->name << " " << p.name;
        ++runs;
      }
  std::printf("%d runs at the ends of the ranges\n", runs);
}

}  // namespace
}  // namespace md
