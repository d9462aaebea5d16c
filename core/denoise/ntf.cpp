#include "denoise/ntf.h"

#include <algorithm>
#include <cfloat>
#include <chrono>
#include <cmath>
#include <string>
#include <type_traits>

#include "denoise/tensor_field.h"
#include "mesh/adjacency.h"
#include "util/parallel.h"
#include "util/team_governor.h"

namespace md {

namespace {

constexpr double kDelta = DBL_EPSILON;      // δ of ALGORITHM.md
const double kMinRho = std::sqrt(DBL_MIN);  // smallest ρ whose square is a normal double

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// Everything the iterations need, allocated once. T is how a tensor is stored: Mat3 in the
// straightforward version, SymTensor (six entries) in the optimised one.
template <typename T>
struct Workspace {
  TensorField field;
  UnfilledVector<T> smoothed;  // A^{t+1} during tensor smoothing (Jacobi double buffer)
  UnfilledVector<double> rho;  // ρ_ij = l_ij l⊥_ij per directed edge; 0 = invalid edge (§7)

  UnfilledVector<T>& tensors();  // the field's A_i in storage T
  // ΔV_i, in the memory of the vertex normals: nothing reads N_i after ρ until the next
  // iteration's tensor stage writes it again (one array of |V| vectors less at the peak).
  std::vector<Vec3>& displacement() { return field.vertex_normals; }
};
template <>
UnfilledVector<Mat3>& Workspace<Mat3>::tensors() {
  return field.tensors;
}
template <>
UnfilledVector<SymTensor>& Workspace<SymTensor>::tensors() {
  return field.sym_tensors;
}

// l, l⊥, ρ per directed edge (Eq. 16 text), from the current positions and normals at i.
// kOneRoot: the optimised version's ρ = sqrt(l² l⊥²), one square root instead of two.
template <bool kOneRoot>
void compute_edge_rho(const TriMesh& mesh, const Adjacency& adj, const std::vector<Vec3>& normals,
                      int threads, UnfilledVector<double>& rho) {
  parallel_for(mesh.vertex_count(), threads, [&](std::size_t i) {
    const Vec3& p = mesh.positions[i];
    const Vec3& n = normals[i];
    for (uint32_t s = adj.neighbor_offsets[i]; s < adj.neighbor_offsets[i + 1]; ++s) {
      const Vec3 d = mesh.positions[adj.neighbors[s]] - p;
      const Vec3 d_perp = d - n.dot(d) * n;
      // Invalid (§7) also when ρ² would underflow: Eq. 22-23 divide by it, and an edge of
      // 1e-80 next to ordinary ones would turn the update into inf/NaN (found by fuzzing).
      if constexpr (kOneRoot) {
        const double l2 = d.squaredNorm(), perp2 = d_perp.squaredNorm();
        const double r2 = l2 * perp2;
        rho[s] = (l2 > 0.0 && perp2 > kDelta * kDelta * l2 && r2 > DBL_MIN) ? std::sqrt(r2) : 0.0;
      } else {
        const double l = d.norm();
        const double l_perp = d_perp.norm();
        const double r = l * l_perp;
        rho[s] = (l > 0.0 && l_perp > kDelta * l && r > kMinRho) ? r : 0.0;
      }
    }
  });
}

// One Jacobi pass of Eq. 17-18 from `current` into `next`; crease and invalid vertices keep A.
template <typename T>
void smooth_tensors_once(const TriMesh& mesh, const Adjacency& adj, const std::vector<FeatureClass>& classes,
                         const UnfilledVector<double>& rho, int threads, const UnfilledVector<T>& current,
                         UnfilledVector<T>& next) {
  parallel_for(mesh.vertex_count(), threads, [&](std::size_t i) {
    const T& a_i = current[i];
    if (classes[i] == FeatureClass::kCrease || classes[i] == FeatureClass::kNone) {
      next[i] = a_i;
      return;
    }
    T pull;
    set_zero(pull);
    double weight_sum = 0.0;
    for (uint32_t s = adj.neighbor_offsets[i]; s < adj.neighbor_offsets[i + 1]; ++s) {
      if (rho[s] == 0.0) continue;
      const uint32_t j = adj.neighbors[s];
      const Vec3 d = mesh.positions[j] - mesh.positions[i];
      if constexpr (std::is_same_v<T, Mat3>) {  // straightforward: Eq. 16-18 as written
        const double kappa = std::sqrt(2.0 * quadratic_form(a_i, d)) / rho[s];  // ||κ~_ij|| (Eq. 16)
        const double w = 1.0 / std::max(kappa, kDelta);                         // Eq. 18
        pull += w * (current[j] - a_i);
        weight_sum += w;
      } else {  // the same weight with one division: 1 / max(r/ρ, δ) = ρ/r when r >= δρ
        const double root = std::sqrt(2.0 * quadratic_form(a_i, d));
        const double w = root >= kDelta * rho[s] ? rho[s] / root : 1.0 / kDelta;
        pull += w * current[j];
        weight_sum += w;
      }
    }
    if (weight_sum <= 0.0) {
      next[i] = a_i;
    } else if constexpr (std::is_same_v<T, Mat3>) {
      next[i] = a_i + pull / weight_sum;  // Eq. 17
    } else {
      next[i] = pull / weight_sum;  // Eq. 17 rearranged: A_i + sum w (A_j - A_i) / W = sum w A_j / W
    }
  });
}

// T passes of smoothing; the result ends in ws.tensors().
template <typename T>
void smooth_tensors(const TriMesh& mesh, const Adjacency& adj, int passes, int threads, Workspace<T>& ws) {
  for (int t = 0; t < passes; ++t) {
    smooth_tensors_once(mesh, adj, ws.field.classes, ws.rho, threads, ws.tensors(), ws.smoothed);
    ws.tensors().swap(ws.smoothed);
  }
}

// Normative vertex update of ALGORITHM.md §4.6 with the step k_i of Eq. 23.
template <typename T>
void compute_displacements(const TriMesh& mesh, const Adjacency& adj, Workspace<T>& ws, int threads,
                           std::vector<Vec3>& displacement) {
  const UnfilledVector<T>& a = ws.tensors();
  parallel_for(mesh.vertex_count(), threads, [&](std::size_t i) {
    displacement[i].setZero();
    if (adj.fixed[i] || ws.field.classes[i] == FeatureClass::kNone) return;
    Vec3 numerator = Vec3::Zero();
    double denominator = 0.0;
    double min_rho_sq = INFINITY;
    for (uint32_t s = adj.neighbor_offsets[i]; s < adj.neighbor_offsets[i + 1]; ++s) {
      const double rho = ws.rho[s];
      if (rho == 0.0) continue;
      const uint32_t j = adj.neighbors[s];
      const Vec3 d = mesh.positions[j] - mesh.positions[i];
      const double rho_sq = rho * rho;
      const Vec3 a_i_d = a[i] * d;
      const Vec3 a_j_d = a[j] * d;
      if constexpr (std::is_same_v<T, Mat3>) {  // straightforward: Eq. 22 as written
        const double w_ij = 1.0 / std::max(2.0 * d.dot(a_i_d) / rho_sq, kDelta * kDelta);  // Eq. 22
        const double w_ji =
            1.0 / std::max(2.0 * d.dot(a_j_d) / rho_sq, kDelta * kDelta);  // reverse edge, ρ_ij
        numerator += (w_ij * a_i_d + w_ji * a_j_d) / rho_sq;
        denominator += w_ij + w_ji;
      } else {  // the same with two divisions: w / ρ² = 1 / max(2 d.A d, δ² ρ²)
        const double u_ij = 1.0 / std::max(2.0 * d.dot(a_i_d), kDelta * kDelta * rho_sq);
        const double u_ji = 1.0 / std::max(2.0 * d.dot(a_j_d), kDelta * kDelta * rho_sq);
        numerator += u_ij * a_i_d + u_ji * a_j_d;
        denominator += (u_ij + u_ji) * rho_sq;
      }
      min_rho_sq = std::min(min_rho_sq, rho_sq);
    }
    if (denominator > 0.0) {
      const double k_i = 0.25 * min_rho_sq;  // Eq. 23
      displacement[i] = (4.0 * k_i / denominator) * numerator;
    }
  });
}

// Applies ΔV (Jacobi) and returns c_n, the mean displacement (Fig. 12).
double apply_displacements(TriMesh& mesh, const std::vector<Vec3>& displacement, int threads) {
  const double sum = parallel_sum(mesh.vertex_count(), threads, [&](std::size_t i) {
    mesh.positions[i] += displacement[i];
    return displacement[i].norm();
  });
  return mesh.vertex_count() > 0 ? sum / static_cast<double>(mesh.vertex_count()) : 0.0;
}

// Algorithm 1. T = Mat3: the straightforward version (full decomposition every iteration);
// T = SymTensor: the optimised one (closed-form eigenvalues, six-entry tensors).
template <typename T>
StatusOr<DenoiseResult> run_ntf(const TriMesh& input, const NtfOptions& options, const RunControl& control) {
  constexpr bool kOptimised = std::is_same_v<T, SymTensor>;
  MD_RETURN_IF_ERROR(validate_options(options));
  MD_RETURN_IF_ERROR(validate_mesh(input));
  const auto start = Clock::now();
  const int threads = control.threads;
  const double epsilon = crease_epsilon(options.crease_angle_deg);
  Adjacency adj = build_adjacency(input, threads);
  std::vector<uint32_t>().swap(
      adj.edge_face_count);  // 4 bytes per directed edge that ntf never reads (it reads `fixed`)
  const double stop_distance = options.stop_tolerance * mean_edge_length(input);

  DenoiseResult result;
  TriMesh& mesh = result.mesh;  // the copy the iterations move
  mesh.triangles = input.triangles;
  mesh.positions.resize(
      input.vertex_count());  // unwritten (Vec3's constructor leaves them): copied in parallel
  parallel_for(input.vertex_count(), threads, [&](std::size_t i) { mesh.positions[i] = input.positions[i]; });
  Workspace<T> ws;
  if constexpr (kOptimised) {
    ws.field.resize_for_iterations(mesh.vertex_count(), mesh.face_count());
  } else {
    ws.field.resize(mesh.vertex_count(), mesh.face_count());
  }
  ws.smoothed.resize(mesh.vertex_count());
  ws.rho.resize(adj.neighbors.size());
  result.convergence.reserve(static_cast<std::size_t>(options.iterations));
  double tensors = 0, edges = 0, smoothing = 0, update = 0;  // seconds per stage, summed over iterations

  TeamGovernor governor(threads);  // the team of each iteration (util/team_governor.h)
  IterationClock iteration_clock;
  for (int n = 0; n < options.iterations; ++n) {
    if (control.cancelled()) return Cancelled();
    const int team = governor.team();
    auto t0 = Clock::now();
    if constexpr (kOptimised) {
      compute_tensor_field_for_iterations(mesh, adj, epsilon, team, ws.field);
    } else {
      compute_tensor_field(mesh, adj, epsilon, team, ws.field);
    }
    tensors += seconds_since(t0);
    t0 = Clock::now();
    compute_edge_rho<kOptimised>(mesh, adj, ws.field.vertex_normals, team, ws.rho);
    edges += seconds_since(t0);
    t0 = Clock::now();
    smooth_tensors(mesh, adj, options.tensor_iterations, team, ws);
    smoothing += seconds_since(t0);
    t0 = Clock::now();
    compute_displacements(mesh, adj, ws, team, ws.displacement());
    const double c_n = apply_displacements(mesh, ws.displacement(), team);
    update += seconds_since(t0);
    result.convergence.push_back(c_n);
    result.iterations_run = n + 1;
    control.report("denoise", n + 1, options.iterations);
    if (stop_distance > 0.0 && c_n < stop_distance) break;
    iteration_clock.lap(governor);
  }

  if (control.cancelled()) return Cancelled();
  const auto t0 = Clock::now();
  std::vector<Vec3> face_normals = std::move(ws.field.face_normals);
  ws = Workspace<T>{};  // §5 needs none of it: its memory goes back before the saliency pass
  result.saliency =
      compute_saliency(mesh, adj, epsilon, threads, face_normals);  // §5: raw tensor of the output
  result.stages = {{"tensors", tensors},
                   {"edges", edges},
                   {"smoothing", smoothing},
                   {"update", update},
                   {"saliency", seconds_since(t0)}};
  control.report("saliency", 1, 1);
  result.seconds = seconds_since(start);
  return result;
}

}  // namespace

StatusOr<DenoiseResult> denoise_ntf(const TriMesh& input, const NtfOptions& options,
                                    const RunControl& control) {
  return run_ntf<SymTensor>(input, options, control);
}

StatusOr<DenoiseResult> denoise_ntf_reference(const TriMesh& input, const NtfOptions& options,
                                              const RunControl& control) {
  return run_ntf<Mat3>(input, options, control);
}

}  // namespace md
