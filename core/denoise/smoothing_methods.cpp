// Laplacian (Eq. 2), Taubin lambda|mu, and anisotropic mean curvature flow (Eq. 5).
#include <chrono>
#include <cmath>

#include "denoise/face_ops.h"
#include "denoise/methods.h"
#include "util/parallel.h"

namespace md {

namespace {

using Clock = std::chrono::steady_clock;

// V_i += step (mean of neighbours - V_i), uniform weights (Eq. 2); fixed vertices stay.
void umbrella_step(std::vector<Vec3>& positions, const Adjacency& adj, double step, int threads,
                   std::vector<Vec3>& next) {
  next.resize(positions.size());
  parallel_for(positions.size(), threads, [&](std::size_t i) {
    const uint32_t b = adj.neighbor_offsets[i], e = adj.neighbor_offsets[i + 1];
    next[i] = positions[i];
    if (adj.fixed[i] || b == e) return;
    Vec3 mean = Vec3::Zero();
    for (uint32_t s = b; s < e; ++s) mean += positions[adj.neighbors[s]];
    next[i] += step * (mean / static_cast<double>(e - b) - positions[i]);
  });
  positions.swap(next);
}

StatusOr<DenoiseResult> umbrella_method(const TriMesh& input, const std::vector<double>& steps,
                                        int iterations, const RunControl& control) {
  MD_RETURN_IF_ERROR(validate_mesh(input));
  const auto start = Clock::now();
  const Adjacency adj = build_adjacency(input, control.threads);
  TriMesh mesh = input;
  std::vector<Vec3> next(mesh.vertex_count()), before;
  std::vector<double> convergence;
  for (int it = 0; it < iterations; ++it) {
    if (control.cancelled()) return Cancelled();
    before = mesh.positions;
    for (double step : steps) umbrella_step(mesh.positions, adj, step, control.threads, next);
    convergence.push_back(mean_displacement(before, mesh.positions));
    control.report("denoise", it + 1, iterations);
  }
  return finish_result(std::move(mesh), std::move(convergence),
                       std::chrono::duration<double>(Clock::now() - start).count());
}

}  // namespace

StatusOr<DenoiseResult> denoise_laplacian(const TriMesh& mesh, const LaplacianOptions& o,
                                          const RunControl& c) {
  if (!(o.lambda > 0 && o.lambda <= 1) || o.iterations < 0)
    return Unprocessable("laplacian: lambda in (0, 1], iterations >= 0");
  return umbrella_method(mesh, {o.lambda}, o.iterations, c);
}

StatusOr<DenoiseResult> denoise_taubin(const TriMesh& mesh, const TaubinOptions& o, const RunControl& c) {
  if (!(o.lambda > 0 && o.mu < -o.lambda) || o.iterations < 0)
    return Unprocessable("taubin: lambda > 0, mu < -lambda, iterations >= 0");
  return umbrella_method(mesh, {o.lambda, o.mu}, o.iterations, c);
}

Status taubin_smooth(std::vector<Vec3>& positions, const Adjacency& adj, const TaubinOptions& o,
                     const RunControl& c) {
  std::vector<Vec3> next;
  for (int it = 0; it < o.iterations; ++it) {
    if (c.cancelled()) return Cancelled();
    umbrella_step(positions, adj, o.lambda, c.threads, next);
    umbrella_step(positions, adj, o.mu, c.threads, next);
  }
  return Status::Ok();
}

namespace {

// H^A(V_i) of Eq. 5 summed over the edges of vertex i: for edge e = (p, q) with f1 holding
// p->q and f2 holding q->p, H_e N_e = |e| (N1 x e^ - N2 x e^), damped by w(H_e).
Vec3 anisotropic_curvature(const TriMesh& mesh, const Adjacency& adj, const std::vector<Vec3>& normals,
                           std::size_t i, double sin_half_phi) {
  Vec3 sum = Vec3::Zero();
  for (uint32_t s = adj.neighbor_offsets[i]; s < adj.neighbor_offsets[i + 1]; ++s) {
    if (adj.edge_face_count[s] != 2) continue;
    const uint32_t j = adj.neighbors[s];
    int f1 = -1, f2 = -1;  // f1 holds i->j, f2 holds j->i
    for (uint32_t fs = adj.face_offsets[i]; fs < adj.face_offsets[i + 1]; ++fs) {
      const Triangle& t = mesh.triangles[adj.face_ids[fs]];
      for (int k = 0; k < 3; ++k) {
        if (t[k] == i && t[(k + 1) % 3] == j) f1 = static_cast<int>(adj.face_ids[fs]);
        if (t[k] == j && t[(k + 1) % 3] == i) f2 = static_cast<int>(adj.face_ids[fs]);
      }
    }
    if (f1 < 0 || f2 < 0) continue;
    const Vec3 d = mesh.positions[j] - mesh.positions[i];
    const double len = d.norm();
    if (len <= 0.0) continue;
    const Vec3 e_hat = d / len;
    const Vec3 h = len * (normals[f1].cross(e_hat) - normals[f2].cross(e_hat));
    const double h_len = h.norm(), lambda_e = 2.0 * len * sin_half_phi;
    const double w = h_len <= lambda_e ? 1.0 : (lambda_e / h_len) * (lambda_e / h_len);
    sum += w * h;
  }
  return 0.5 * sum;
}

}  // namespace

StatusOr<DenoiseResult> denoise_amcf(const TriMesh& input, const AmcfOptions& o, const RunControl& control) {
  MD_RETURN_IF_ERROR(validate_mesh(input));
  if (!(o.crease_angle_deg > 0 && o.crease_angle_deg < 180) || !(o.step > 0) || o.iterations < 0)
    return Unprocessable("amcf: crease_angle in (0, 180), step > 0, iterations >= 0");
  const auto start = Clock::now();
  const Adjacency adj = build_adjacency(input, control.threads);
  TriMesh mesh = input;
  const double k = o.step * std::pow(mean_edge_length(input), 2);
  const double sin_half_phi = std::sin(0.5 * o.crease_angle_deg * M_PI / 180.0);
  std::vector<double> convergence;
  int step = 0;
  MD_RETURN_IF_ERROR(explicit_steps(
      mesh, adj, o.iterations, control, step, o.iterations, convergence,
      [&](std::size_t i, const FaceGeometry& g) {
        double ring_area = 0.0;  // S: area of the 1-ring
        for (uint32_t s = adj.face_offsets[i]; s < adj.face_offsets[i + 1]; ++s)
          ring_area += g.areas[adj.face_ids[s]];
        if (!(ring_area > 0.0)) return mesh.positions[i];
        return Vec3(mesh.positions[i] +
                    (3.0 * k / ring_area) * anisotropic_curvature(mesh, adj, g.normals, i, sin_half_phi));
      }));
  return finish_result(std::move(mesh), std::move(convergence),
                       std::chrono::duration<double>(Clock::now() - start).count());
}

}  // namespace md
