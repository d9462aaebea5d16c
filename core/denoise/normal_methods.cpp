// Methods that filter face normals and then move vertices to fit them: the face-normal-field
// update (Eq. 6), bilateral normal filtering (Zheng et al. 2011) and guided normal filtering
// (Zhang et al. 2015).
#include <chrono>
#include <cmath>

#include "denoise/face_ops.h"
#include "denoise/methods.h"
#include "util/parallel.h"

namespace md {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// Repeated bilateral passes with the current normals as their own guide.
std::vector<Vec3> bilateral_filter(const FaceRing& ring, const FaceGeometry& g, double sigma_c,
                                   double sigma_s, int passes, int threads, const RunControl& control,
                                   int& step, int total) {
  std::vector<Vec3> normals = g.normals, next(normals.size());
  BilateralBuffers bilateral;
  for (int p = 0; p < passes && !control.cancelled(); ++p) {
    bilateral_normal_pass(ring, g, normals, {sigma_c, sigma_s}, threads, normals, next, bilateral);
    normals.swap(next);
    control.report("denoise", ++step, total);
  }
  return normals;
}

StatusOr<DenoiseResult> vertex_updates(TriMesh mesh, const Adjacency& adj, const std::vector<Vec3>& normals,
                                       int iterations, const RunControl& control, int step, int total,
                                       Clock::time_point start) {
  std::vector<double> convergence;
  VertexUpdateBuffers buffers;
  for (int it = 0; it < iterations; ++it) {
    if (control.cancelled()) return Cancelled();
    const std::vector<Vec3> before = mesh.positions;
    vertex_update_from_normals(mesh, adj, adj.fixed, normals, control.threads, buffers);
    convergence.push_back(mean_displacement(before, mesh.positions));
    control.report("denoise", ++step, total);
  }
  return finish_result(std::move(mesh), std::move(convergence), since(start));
}

}  // namespace

StatusOr<DenoiseResult> denoise_fnf(const TriMesh& input, const FnfOptions& o, const RunControl& control) {
  MD_RETURN_IF_ERROR(validate_mesh(input));
  if (o.normal_passes < 0 || !(o.sigma_s > 0) || !(o.step > 0 && o.step <= 1) || o.iterations < 0)
    return Unprocessable("fnf: normal_passes >= 0, sigma_s > 0, step in (0, 1], iterations >= 0");
  const auto start = Clock::now();
  const FilterSetup setup = prepare_filter(input, control.threads);
  int step = 0;
  const int total = o.normal_passes + o.iterations;
  const std::vector<Vec3> filtered = bilateral_filter(setup.ring, setup.geometry, setup.unit, o.sigma_s,
                                                      o.normal_passes, control.threads, control, step, total);
  TriMesh mesh = input;
  std::vector<double> convergence;
  const Adjacency& adj = setup.adj;
  // Eq. 6: each face pulls its two edges at i onto its filtered plane, weighted by area.
  MD_RETURN_IF_ERROR(explicit_steps(
      mesh, adj, o.iterations, control, step, total, convergence, [&](std::size_t i, const FaceGeometry& g) {
        Vec3 sum = Vec3::Zero();
        double weight = 0.0;
        for (uint32_t s = adj.face_offsets[i]; s < adj.face_offsets[i + 1]; ++s) {
          const uint32_t f = adj.face_ids[s];
          const Vec3& n = filtered[f];
          for (uint32_t j : mesh.triangles[f])
            if (j != i) sum += g.areas[f] * n * n.dot(mesh.positions[j] - mesh.positions[i]);
          weight += g.areas[f];
        }
        return weight > 0.0 ? Vec3(mesh.positions[i] + (o.step / weight) * sum) : mesh.positions[i];
      }));
  return finish_result(std::move(mesh), std::move(convergence), since(start));
}

StatusOr<DenoiseResult> denoise_bilateral_normal(const TriMesh& input, const BilateralNormalOptions& o,
                                                 const RunControl& control) {
  MD_RETURN_IF_ERROR(validate_mesh(input));
  if (!(o.sigma_c_multiple > 0) || !(o.sigma_s > 0) || o.normal_iterations < 0 || o.vertex_iterations < 0)
    return Unprocessable("bilateral-normal: sigmas > 0, iterations >= 0");
  const auto start = Clock::now();
  const FilterSetup setup = prepare_filter(input, control.threads);
  int step = 0;
  const int total = o.normal_iterations + o.vertex_iterations;
  const std::vector<Vec3> filtered =
      bilateral_filter(setup.ring, setup.geometry, o.sigma_c_multiple * setup.unit, o.sigma_s,
                       o.normal_iterations, control.threads, control, step, total);
  if (control.cancelled()) return Cancelled();
  return vertex_updates(input, setup.adj, filtered, o.vertex_iterations, control, step, total, start);
}

namespace {

// Faces whose centroid lies within `radius` of face f's, found by growing over the face ring.
// One thread (about 0.5 s at 1M triangles, bench/cancel), so it looks at a cancel every
// kCancelStride faces and then stops unfinished (the caller sees the cancel).
constexpr std::size_t kCancelStride = 4096;
FaceRing radius_neighbourhoods(const FaceRing& ring, const FaceGeometry& g, double radius,
                               const RunControl& control) {
  const std::size_t m = g.centroids.size();
  FaceRing out;
  out.offsets.assign(m + 1, 0);
  std::vector<uint32_t> frontier, found, mark(m, UINT32_MAX);
  for (std::size_t f = 0; f < m; ++f) {
    if (f % kCancelStride == 0 && control.cancelled()) return out;
    found.clear();
    frontier.assign(1, static_cast<uint32_t>(f));
    mark[f] = static_cast<uint32_t>(f);
    while (!frontier.empty()) {
      const uint32_t h = frontier.back();
      frontier.pop_back();
      for (uint32_t s = ring.offsets[h]; s < ring.offsets[h + 1]; ++s) {
        const uint32_t k = ring.faces[s];
        if (mark[k] == f || (g.centroids[k] - g.centroids[f]).norm() > radius) continue;
        mark[k] = static_cast<uint32_t>(f);
        found.push_back(k);
        frontier.push_back(k);
      }
    }
    out.faces.insert(out.faces.end(), found.begin(), found.end());
    out.offsets[f + 1] = static_cast<uint32_t>(out.faces.size());
  }
  return out;
}

bool share_edge(const Triangle& a, const Triangle& b) {
  int shared = 0;
  for (uint32_t u : a) shared += (u == b[0] || u == b[1] || u == b[2]);
  return shared == 2;
}

// Zhang et al. 2015, guidance normals: patch P_j = face j and its ring; consistency
// H = (max normal difference in P) x (max edge normal difference / (eps + sum of them));
// each face takes the area-weighted mean normal of the most consistent patch containing it.
void guidance_normals(const TriMesh& mesh, const FaceRing& ring, const FaceGeometry& g,
                      const std::vector<Vec3>& normals, int threads, std::vector<Vec3>& guide) {
  const std::size_t m = normals.size();
  std::vector<double> consistency(m);
  std::vector<Vec3> mean_normal(m);
  parallel_for(m, threads, [&](std::size_t j) {
    double max_diff = 0.0, max_edge = 0.0, sum_edge = 0.0;
    Vec3 mean = g.areas[j] * normals[j];
    const uint32_t b = ring.offsets[j], e = ring.offsets[j + 1];
    auto face = [&](uint32_t k) {
      return k == e ? static_cast<uint32_t>(j) : ring.faces[k];
    };  // slot e = j itself
    for (uint32_t x = b; x <= e; ++x) {
      const uint32_t fx = face(x);
      if (x < e) mean += g.areas[fx] * normals[fx];
      for (uint32_t y = x + 1; y <= e; ++y) {
        const uint32_t fy = face(y);
        const double d = (normals[fx] - normals[fy]).norm();
        max_diff = std::max(max_diff, d);
        if (share_edge(mesh.triangles[fx], mesh.triangles[fy])) {
          max_edge = std::max(max_edge, d);
          sum_edge += d;
        }
      }
    }
    consistency[j] = max_diff * max_edge / (1e-9 + sum_edge);
    const double len = mean.norm();
    mean_normal[j] = len > 0.0 ? Vec3(mean / len) : normals[j];
  });
  parallel_for(m, threads, [&](std::size_t i) {
    std::size_t best = i;
    for (uint32_t s = ring.offsets[i]; s < ring.offsets[i + 1]; ++s)
      if (consistency[ring.faces[s]] < consistency[best]) best = ring.faces[s];
    guide[i] = mean_normal[best];
  });
}

}  // namespace

StatusOr<DenoiseResult> denoise_guided_normal(const TriMesh& input, const GuidedNormalOptions& o,
                                              const RunControl& control) {
  MD_RETURN_IF_ERROR(validate_mesh(input));
  if (!(o.radius_multiple > 0) || !(o.sigma_c_multiple > 0) || !(o.sigma_s > 0) || o.normal_iterations < 0 ||
      o.vertex_iterations < 0)
    return Unprocessable("guided-normal: radius and sigmas > 0, iterations >= 0");
  const auto start = Clock::now();
  const FilterSetup setup = prepare_filter(input, control.threads);
  const FaceGeometry& g = setup.geometry;
  const double unit = setup.unit;
  const FaceRing neighbourhood = radius_neighbourhoods(setup.ring, g, o.radius_multiple * unit, control);
  std::vector<Vec3> normals = g.normals, guide(normals.size()), next(normals.size());
  BilateralBuffers bilateral;
  int step = 0;
  const int total = o.normal_iterations + o.vertex_iterations;
  for (int it = 0; it < o.normal_iterations; ++it) {
    if (control.cancelled()) return Cancelled();  // also ends an unfinished neighbourhood
    guidance_normals(input, setup.ring, g, normals, control.threads, guide);
    bilateral_normal_pass(neighbourhood, g, guide, {o.sigma_c_multiple * unit, o.sigma_s}, control.threads,
                          normals, next, bilateral);
    normals.swap(next);
    control.report("denoise", ++step, total);
  }
  return vertex_updates(input, setup.adj, normals, o.vertex_iterations, control, step, total, start);
}

}  // namespace md
