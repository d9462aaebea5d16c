// Properties of the normal-tensor denoiser (ALGORITHM.md), each asserting a number.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <atomic>
#include <random>

#include "denoise/ntf.h"
#include "denoise/tensor_field.h"
#include "eval/metrics.h"
#include "helpers.h"
#include "mesh/adjacency.h"

namespace md {
namespace {

int count_class(const VertexSaliency& s, FeatureClass c) {
  return static_cast<int>(std::count(s.classes.begin(), s.classes.end(), c));
}

TEST(Ntf, CreaseEpsilonFromAngle) {
  EXPECT_NEAR(crease_epsilon(10.0), 129.646, 1e-3);  // Eq. 11 inverted
  EXPECT_NEAR(2.0 * std::atan(std::sqrt(1.0 / (100.0 + 1.0))) * 180 / M_PI, 11.36, 0.01);
}

TEST(Ntf, CleanCubeHasEightCornersCreaseEdgesAndSurfaceFaces) {
  const int n = 8;
  const TriMesh cube = test::grid_cube(n);
  const VertexSaliency s = compute_saliency(cube, 10.0);
  EXPECT_EQ(count_class(s, FeatureClass::kCorner), 8);
  EXPECT_EQ(count_class(s, FeatureClass::kCrease), 12 * (n - 1));
  EXPECT_EQ(count_class(s, FeatureClass::kSurface), 6 * (n - 1) * (n - 1));
  for (std::size_t v = 0; v < cube.vertex_count(); ++v) {
    const Vec3& p = cube.positions[v];
    int on_faces = 0, free_axis = -1;
    for (int k = 0; k < 3; ++k) {
      if (std::abs(std::abs(p[k]) - 1.0) < 1e-12) {
        ++on_faces;
      } else {
        free_axis = k;
      }
    }
    const FeatureClass expected = on_faces == 3   ? FeatureClass::kCorner
                                  : on_faces == 2 ? FeatureClass::kCrease
                                                  : FeatureClass::kSurface;
    ASSERT_EQ(s.classes[v], expected) << "vertex " << v;
    if (expected == FeatureClass::kCrease) {
      EXPECT_NEAR(std::abs(s.directions[v][free_axis]), 1.0, 1e-9);
    }
  }
}

// Two flat half-planes folded along x = 0 with a mirror-symmetric triangulation, so the fold
// vertex sees both planes with equal weight: its normals differ by `dihedral_deg`.
TriMesh folded_sheet(double dihedral_deg) {
  const int n = 4;
  const double slope = std::tan(0.5 * dihedral_deg * M_PI / 180.0);
  TriMesh m;
  for (int j = 0; j <= 2 * n; ++j)
    for (int i = 0; i <= 2 * n; ++i) {
      const double x = (i - n) / double(n), y = (j - n) / double(n);
      m.positions.emplace_back(x, y, -slope * std::abs(x));
    }
  auto id = [&](int i, int j) { return static_cast<uint32_t>(j * (2 * n + 1) + i); };
  for (int j = 0; j < 2 * n; ++j)
    for (int i = 0; i < 2 * n; ++i) {
      if (i >= n) {
        m.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
        m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
      } else {  // mirror image of the right half
        m.triangles.push_back({id(i, j), id(i + 1, j), id(i, j + 1)});
        m.triangles.push_back({id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
      }
    }
  return m;
}

// Crease specks of up to eight vertices in the middle of a face of the clean cube go back to
// surface with the face's normal; a crease of nine stays, and so do the cube's own creases and
// corners.
TEST(Ntf, CreaseSpecksOfUpToEightVerticesBecomeSurface) {
  const int n = 16;
  const TriMesh cube = test::grid_cube(n);
  const Adjacency adj = build_adjacency(cube, 1);
  const double epsilon = crease_epsilon(10.0);
  const VertexSaliency clean = compute_saliency(cube, 10.0);
  std::vector<Vec3> face_normals;
  for (const Triangle& t : cube.triangles)
    face_normals.push_back((cube.positions[t[1]] - cube.positions[t[0]])
                               .cross(cube.positions[t[2]] - cube.positions[t[0]])
                               .normalized());
  // Vertices k = first..last of the row y = 0 on the face z = 1, in the middle of that face.
  auto row = [&](int first, int last) {
    std::vector<uint32_t> ids;
    for (uint32_t v = 0; v < cube.vertex_count(); ++v) {
      const Vec3& p = cube.positions[v];
      const double k = (p.x() + 1.0) * n / 2.0;
      if (std::abs(p.z() - 1.0) < 1e-12 && std::abs(p.y()) < 1e-12 && k > first - 0.5 && k < last + 0.5)
        ids.push_back(v);
    }
    return ids;
  };
  for (const auto& [first, last] : {std::pair{8, 8}, {7, 8}, {4, 11}}) {
    const std::vector<uint32_t> speck = row(first, last);
    ASSERT_EQ(speck.size(), static_cast<std::size_t>(last - first + 1));
    VertexSaliency s = clean;
    for (uint32_t x : speck) s.classes[x] = FeatureClass::kCrease;
    drop_crease_specks(cube, adj, face_normals, epsilon, 1, s);
    EXPECT_EQ(s.classes, clean.classes) << speck.size() << " crease vertices on a face";
    for (uint32_t x : speck) EXPECT_NEAR(std::abs(s.directions[x].dot(clean.directions[x])), 1.0, 1e-12);
  }
  VertexSaliency crease = clean;
  for (uint32_t x : row(4, 12)) crease.classes[x] = FeatureClass::kCrease;
  const std::vector<FeatureClass> before = crease.classes;
  drop_crease_specks(cube, adj, face_normals, epsilon, 1, crease);
  EXPECT_EQ(crease.classes, before) << "a crease of nine vertices is kept";
}

TEST(Ntf, DihedralAngleAroundTheCreaseAngleFlipsTheClass) {
  const uint32_t fold_center = 4 * 9 + 4;
  for (double phi : {10.0, 30.0}) {
    EXPECT_EQ(compute_saliency(folded_sheet(phi * 1.02), phi).classes[fold_center], FeatureClass::kCrease)
        << phi;
    EXPECT_EQ(compute_saliency(folded_sheet(phi * 0.98), phi).classes[fold_center], FeatureClass::kSurface)
        << phi;
  }
}

TEST(Ntf, TensorDecompositionMatchesAGeneralEigenSolver) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 200; ++trial) {
    Mat3 tensor = Mat3::Zero();
    for (int k = 0; k < 4; ++k) {
      Vec3 n(u(rng), u(rng), u(rng));
      n.normalize();
      tensor += (0.1 + std::abs(u(rng))) * n * n.transpose();
    }
    tensor /= tensor.trace();
    Vec3 sigma;
    Mat3 frame;
    decompose_tensor(tensor, sigma, frame);
    EXPECT_GE(sigma[0], sigma[1]);
    EXPECT_GE(sigma[1], sigma[2]);
    EXPECT_NEAR((frame * sigma.asDiagonal() * frame.transpose() - tensor).norm(), 0.0, 1e-12);
    EXPECT_NEAR((frame.transpose() * frame - Mat3::Identity()).norm(), 0.0, 1e-12);
    Eigen::EigenSolver<Mat3> general(tensor);  // Hessenberg/Schur: an independent algorithm
    std::vector<double> ref = {general.eigenvalues()[0].real(), general.eigenvalues()[1].real(),
                               general.eigenvalues()[2].real()};
    std::sort(ref.rbegin(), ref.rend());
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(sigma[k], std::max(ref[k], 0.0), 1e-12);
  }
}

TEST(Ntf, CleanCubeAndOctahedronAreNearFixedPoints) {
  for (const TriMesh& clean : {test::grid_cube(8), test::subdivided_octahedron(4)}) {
    auto r = denoise_ntf(clean);
    ASSERT_TRUE(r.ok()) << r.status().message();
    EXPECT_LT(mean_normal_error_deg(r.value().mesh, clean), 0.5);
    EXPECT_LT(std::abs(volume_change_pct(r.value().mesh, clean)), 0.2);
  }
}

// Plain uniform Laplacian smoothing (Eq. 2, lambda 0.5), the baseline that shrinks.
TriMesh laplacian_smooth(TriMesh m, int iterations) {
  const Adjacency adj = build_adjacency(m);
  for (int it = 0; it < iterations; ++it) {
    std::vector<Vec3> next = m.positions;
    for (std::size_t i = 0; i < m.vertex_count(); ++i) {
      Vec3 mean = Vec3::Zero();
      const uint32_t b = adj.neighbor_offsets[i], e = adj.neighbor_offsets[i + 1];
      for (uint32_t s = b; s < e; ++s) mean += m.positions[adj.neighbors[s]];
      next[i] += 0.5 * (mean / double(e - b) - m.positions[i]);
    }
    m.positions = next;
  }
  return m;
}

TEST(Ntf, NoisyOctahedronHalvesNormalErrorWithoutShrinking) {
  const TriMesh clean = test::subdivided_octahedron(4);
  ASSERT_EQ(clean.vertex_count(), 1026u);
  for (uint32_t seed = 1; seed <= 8; ++seed) {  // eight noise realisations, each must hold
    const TriMesh noisy = test::add_noise(clean, 0.2, seed);
    auto r = denoise_ntf(noisy);
    ASSERT_TRUE(r.ok());
    const double before = mean_normal_error_deg(noisy, clean);
    const double after = mean_normal_error_deg(r.value().mesh, clean);
    EXPECT_LT(after, 0.5 * before) << "seed " << seed << ": " << before << " -> " << after;
    EXPECT_LT(std::abs(volume_change_pct(r.value().mesh, clean)), 0.5) << "seed " << seed;
    EXPECT_LT(volume_change_pct(laplacian_smooth(noisy, 40), clean), -2.0)
        << "seed " << seed;  // the baseline shrinks
  }
}

TEST(Ntf, TorusVolumeSettlesBetween20And60Iterations) {
  const TriMesh clean = test::torus(1.0, 0.4, 48, 28);  // 1344 vertices, 2688 faces (paper Fig. 7)
  const TriMesh noisy = test::add_noise(clean, 0.2, 99);
  NtfOptions o20, o60;
  o20.iterations = 20;
  o60.iterations = 60;
  const auto r20 = denoise_ntf(noisy, o20), r60 = denoise_ntf(noisy, o60);
  ASSERT_TRUE(r20.ok() && r60.ok());
  const double v20 = signed_volume(r20.value().mesh), v60 = signed_volume(r60.value().mesh);
  EXPECT_LT(std::abs(v60 - v20) / std::abs(v20) * 100.0, 0.5);
}

TEST(Ntf, ConvergenceSeriesDecreases) {
  const TriMesh noisy = test::add_noise(test::subdivided_octahedron(4), 0.2, 5);
  auto r = denoise_ntf(noisy);
  ASSERT_TRUE(r.ok());
  const std::vector<double>& c = r.value().convergence;
  ASSERT_EQ(c.size(), 40u);
  EXPECT_LT(c.back(), 0.25 * c.front());
}

TEST(Ntf, OneAndTwoThreadsAreBitIdentical) {
  const TriMesh noisy = test::add_noise(test::grid_cube(24), 0.2, 3);  // 3458 vertices: parallel path
  RunControl one, two;
  one.threads = 1;
  two.threads = 2;
  auto a = denoise_ntf(noisy, {}, one), b = denoise_ntf(noisy, {}, two);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a.value().mesh.positions, b.value().mesh.positions);
  EXPECT_EQ(a.value().saliency.saliency, b.value().saliency.saliency);
  EXPECT_EQ(a.value().saliency.classes, b.value().saliency.classes);
  EXPECT_EQ(a.value().convergence, b.value().convergence);
}

// The optimised iterations (closed-form eigenvalues, E3 only at creases) against the
// straightforward ones (full iterative decomposition): the issue allows 1e-9 of the diagonal.
// The optimised field skips the eigenvalues where invariant bounds prove a vertex is surface:
// those bounds must never claim a vertex the full decomposition classes otherwise, at any
// crease angle, on meshes from clean to very noisy; and the screen must do its job.
TEST(Ntf, SurfaceScreenAgreesWithTheFullDecomposition) {
  const std::vector<TriMesh> meshes = {test::grid_cube(10), test::add_noise(test::grid_cube(10), 0.05, 3),
                                       test::add_noise(test::subdivided_octahedron(4), 0.2, 4),
                                       test::add_noise(test::torus(1.0, 0.4, 40, 24), 0.5, 5)};
  std::size_t surface = 0, total = 0;
  for (const TriMesh& mesh : meshes) {
    const Adjacency adj = build_adjacency(mesh);
    for (double angle : {2.0, 10.0, 30.0, 60.0}) {
      TensorField full, fast;
      full.resize(mesh.vertex_count(), mesh.face_count());
      fast.resize_for_iterations(mesh.vertex_count(), mesh.face_count());
      compute_tensor_field(mesh, adj, crease_epsilon(angle), 1, full);
      compute_tensor_field_for_iterations(mesh, adj, crease_epsilon(angle), 1, fast);
      EXPECT_EQ(fast.classes, full.classes) << "crease angle " << angle;
      for (std::size_t v = 0; v < mesh.vertex_count(); ++v) {
        surface += full.classes[v] == FeatureClass::kSurface;
        if (full.classes[v] == FeatureClass::kCrease) continue;  // rebuilt by 3.3 in both, tested below
        EXPECT_LE((fast.sym_tensors[v].full() - full.tensors[v]).norm(), 1e-15) << "vertex " << v;
      }
      total += mesh.vertex_count();
    }
  }
  EXPECT_GT(surface, total / 4);  // the meshes do exercise the screen
}

TEST(Ntf, OptimisedAndStraightforwardVersionsAgree) {
  const std::vector<TriMesh> meshes = {test::add_noise(test::grid_cube(12), 0.2, 5),
                                       test::add_noise(test::subdivided_octahedron(4), 0.3, 6),
                                       test::add_noise(test::torus(1.0, 0.4, 48, 28), 0.2, 7)};
  for (const TriMesh& noisy : meshes) {
    auto fast = denoise_ntf(noisy), reference = denoise_ntf_reference(noisy);
    ASSERT_TRUE(fast.ok() && reference.ok());
    EXPECT_LE(test::max_deviation_over_diagonal(reference.value().mesh, fast.value().mesh), 1e-9);
    EXPECT_EQ(fast.value().saliency.classes, reference.value().saliency.classes);
    EXPECT_EQ(fast.value().iterations_run, reference.value().iterations_run);
  }
}

TEST(Ntf, ProgressIsReportedEveryIterationAndCancelStopsWithinOne) {
  const TriMesh noisy = test::add_noise(test::subdivided_octahedron(3), 0.2, 8);
  std::atomic<bool> cancel{false};
  std::vector<int> seen;
  RunControl control;
  control.cancel = &cancel;
  control.on_progress = [&](const Progress& p) {
    if (std::string(p.stage) != "denoise") return;
    seen.push_back(p.iteration);
    EXPECT_EQ(p.total, 40);
    if (p.iteration == 3) cancel = true;
  };
  auto r = denoise_ntf(noisy, {}, control);
  EXPECT_EQ(r.status().code(), StatusCode::kCancelled);
  EXPECT_EQ(seen, (std::vector<int>{1, 2, 3}));
}

TEST(Ntf, RejectsOptionsOutOfRange) {
  const TriMesh m = test::subdivided_octahedron(1);
  NtfOptions o;
  o.crease_angle_deg = 0.0;
  EXPECT_EQ(denoise_ntf(m, o).status().code(), StatusCode::kUnprocessable);
  o = {};
  o.iterations = -1;
  EXPECT_EQ(denoise_ntf(m, o).status().code(), StatusCode::kUnprocessable);
}

TEST(Ntf, DegenerateFacesIsolatedAndBoundaryVerticesStayFiniteAndFixed) {
  TriMesh m = test::add_noise(test::subdivided_octahedron(3), 0.1, 4);
  m.positions.push_back({9, 9, 9});       // isolated: never moved
  m.positions.push_back(m.positions[0]);  // coincides with vertex 0
  const uint32_t dup = static_cast<uint32_t>(m.positions.size() - 1);
  m.triangles.push_back({0, dup, 1});           // zero-area face: weight 0
  m.triangles.erase(m.triangles.begin() + 10);  // opens a hole: boundary vertices
  auto r = denoise_ntf(m);
  ASSERT_TRUE(r.ok());
  for (const Vec3& p : r.value().mesh.positions) ASSERT_TRUE(p.allFinite());
  EXPECT_EQ(r.value().mesh.positions[dup - 1], m.positions[dup - 1]);
  EXPECT_EQ(r.value().saliency.classes[dup - 1], FeatureClass::kNone);
  const Adjacency adj = build_adjacency(m);
  int fixed = 0;
  for (std::size_t v = 0; v < m.vertex_count(); ++v)
    if (adj.fixed[v]) {
      ++fixed;
      EXPECT_EQ(r.value().mesh.positions[v], m.positions[v]);
    }
  EXPECT_GE(fixed, 3);
}

}  // namespace
}  // namespace md
