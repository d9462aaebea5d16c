#include "denoise/tensor_field.h"

#include <Eigen/Eigenvalues>
#include <cmath>

#include "denoise/ntf_options.h"
#include "util/parallel.h"

namespace md {

void TensorField::resize(std::size_t vertices, std::size_t faces) {
  face_normals.resize(faces);
  vertex_normals.resize(vertices);
  tensors.resize(vertices);
  eigenvalues.resize(vertices);
  frames.resize(vertices);
  classes.resize(vertices);
}

void TensorField::resize_for_iterations(std::size_t vertices, std::size_t faces) {
  face_normals.resize(faces);
  corner_weights.resize(3 * faces);
  vertex_normals.resize(vertices);
  sym_tensors.resize(vertices);
  classes.resize(vertices);
}

void decompose_tensor(const Mat3& tensor, Vec3& eigenvalues, Mat3& frame) {
  // Eigen's iterative solver (tridiagonalisation + QR) sorts ascending; we want descending.
  Eigen::SelfAdjointEigenSolver<Mat3> solver(tensor, Eigen::ComputeEigenvectors);
  const Vec3& ascending = solver.eigenvalues();
  const Mat3& vectors = solver.eigenvectors();
  for (int k = 0; k < 3; ++k) {
    eigenvalues[k] = std::max(ascending[2 - k], 0.0);  // round-off below 0 (§2)
    frame.col(k) = vectors.col(2 - k);
  }
}

FeatureClass classify_eigenvalues(const Vec3& sigma, double epsilon) {
  const double surface = sigma[0] - sigma[1];  // Eq. 9
  const double crease = epsilon * (sigma[1] - sigma[2]);
  const double corner = epsilon * sigma[2];
  if (surface >= crease && surface >= corner) return FeatureClass::kSurface;
  if (crease >= corner) return FeatureClass::kCrease;
  return FeatureClass::kCorner;
}

namespace {

Vec3 unit_or_zero(const Vec3& cross, double length) {
  return length > 0.0 ? Vec3(cross / length) : Vec3::Zero();  // degenerate face: no normal (§7)
}

// Unit face normals.
void compute_face_normals(const TriMesh& mesh, int threads, std::vector<Vec3>& normals) {
  parallel_for(mesh.face_count(), threads, [&](std::size_t f) {
    const Triangle& t = mesh.triangles[f];
    const Vec3& a = mesh.positions[t[0]];
    const Vec3 c = (mesh.positions[t[1]] - a).cross(mesh.positions[t[2]] - a);
    normals[f] = unit_or_zero(c, c.norm());
  });
}

// Unit face normals and, per corner, the Max 1999 weight sin(theta) / (|e1| |e2|) =
// |e1 x e2| / (|e1|^2 |e2|^2), computed once per face instead of at each of its three vertices
// (which then need neither the corner's positions nor a division); 0 where the corner adds
// nothing (degenerate face or zero-length edge, §7).
void compute_face_normals_and_corner_weights(const TriMesh& mesh, int threads, std::vector<Vec3>& normals,
                                             UnfilledVector<double>& corner_weights) {
  parallel_for(mesh.face_count(), threads, [&](std::size_t f) {
    const Triangle& t = mesh.triangles[f];
    const Vec3& p0 = mesh.positions[t[0]];
    const Vec3 e01 = mesh.positions[t[1]] - p0, e02 = mesh.positions[t[2]] - p0;
    const Vec3 c = e01.cross(e02);
    const double double_area = c.norm();
    normals[f] = unit_or_zero(c, double_area);
    const double l01 = e01.squaredNorm(), l02 = e02.squaredNorm();
    const double l12 = (mesh.positions[t[2]] - mesh.positions[t[1]]).squaredNorm();
    const double denominators[3] = {l01 * l02, l01 * l12, l02 * l12};  // corner k: its two edges
    for (int k = 0; k < 3; ++k) {
      const bool adds = double_area > 0.0 && denominators[k] > 0.0;
      corner_weights[3 * f + k] = adds ? double_area / denominators[k] : 0.0;
    }
  });
}

// accumulate_tensor for the optimised iterations: the same sums into six entries, with the
// weights of compute_face_normals_and_corner_weights.
bool accumulate_tensor_fast(const Adjacency& adj, const TensorField& field, std::size_t v, SymTensor& tensor,
                            Vec3& normal) {
  SymTensor sum{};  // a local, so that it stays in registers (tensor may alias what the loop reads)
  Vec3 normal_sum = Vec3::Zero();
  double weight_sum = 0.0;
  for (uint32_t s = adj.face_offsets[v]; s < adj.face_offsets[v + 1]; ++s) {
    const uint32_t f = adj.face_ids[s];
    const double w = field.corner_weights[3 * std::size_t{f} + adj.face_corners[s]];
    if (w == 0.0) continue;  // adds nothing (a weight that underflows to 0 would add zeros)
    const Vec3& n = field.face_normals[f];
    const Vec3 wn = w * n;
    sum += SymTensor{wn[0] * n[0], wn[1] * n[1], wn[2] * n[2], wn[0] * n[1], wn[0] * n[2], wn[1] * n[2]};
    normal_sum += wn;
    weight_sum += w;
  }
  const double len = normal_sum.norm();
  if (!(weight_sum > 0.0) || !(len > 0.0) || !std::isfinite(weight_sum)) {
    tensor = SymTensor{};
    normal.setZero();
    return false;
  }
  tensor = sum / weight_sum;  // trace 1 (§2, not in paper)
  normal = normal_sum / len;
  return true;
}

// Eq. 7 with Max weights at vertex v, and the Max-weighted vertex normal. Returns false for an
// invalid vertex (no incident face with positive weight, or a zero normal sum).
bool accumulate_tensor(const TriMesh& mesh, const Adjacency& adj, const std::vector<Vec3>& face_normals,
                       std::size_t v, Mat3& tensor, Vec3& normal) {
  tensor.setZero();
  Vec3 normal_sum = Vec3::Zero();
  double weight_sum = 0.0;
  const Vec3& p = mesh.positions[v];
  for (uint32_t s = adj.face_offsets[v]; s < adj.face_offsets[v + 1]; ++s) {
    const uint32_t f = adj.face_ids[s];
    const Vec3& n = face_normals[f];
    if (n.isZero(0.0)) continue;
    const Triangle& t = mesh.triangles[f];
    const int c = adj.face_corners[s];
    const Vec3 e1 = mesh.positions[t[(c + 1) % 3]] - p;
    const Vec3 e2 = mesh.positions[t[(c + 2) % 3]] - p;
    const double denom = e1.squaredNorm() * e2.squaredNorm();
    if (denom <= 0.0) continue;
    const double w = e1.cross(e2).norm() / denom;  // Max 1999: sin(theta)/(|e1||e2|)
    tensor.noalias() += w * n * n.transpose();
    normal_sum += w * n;
    weight_sum += w;
  }
  const double len = normal_sum.norm();
  if (!(weight_sum > 0.0) || !(len > 0.0) || !std::isfinite(weight_sum)) {
    tensor.setZero();
    normal.setZero();
    return false;
  }
  tensor /= weight_sum;  // trace 1 (§2, not in paper)
  normal = normal_sum / len;
  return true;
}

// Section 3.3: orient E1 with the normal, make the frame right-handed, and for a crease vertex
// replace E1/E2 by the normal orthogonalised against the crease direction E3.
void reconfigure(const Vec3& normal, FeatureClass cls, const Vec3& sigma, Mat3& frame, Mat3& tensor) {
  if (frame.col(0).dot(normal) < 0.0) frame.col(0) = -frame.col(0);
  frame.col(2) = frame.col(0).cross(frame.col(1));
  if (cls != FeatureClass::kCrease) return;  // A unchanged for surface/corner vertices
  const Vec3 e3 = frame.col(2);
  const Vec3 projected = normal - normal.dot(e3) * e3;
  const double len = projected.norm();
  if (len >= 1e-12) {
    frame.col(0) = projected / len;
    frame.col(1) = e3.cross(frame.col(0));
  }
  tensor.noalias() = frame * sigma.asDiagonal() * frame.transpose();
}

// Eq. 8-10 and 3.3 at a valid vertex with the full decomposition: eigenvalues, class, and the
// reconfigured frame and tensor.
FeatureClass analyse_tensor(double epsilon, const Vec3& normal, Mat3& tensor, Vec3& sigma, Mat3& frame) {
  decompose_tensor(tensor, sigma, frame);
  const FeatureClass cls = classify_eigenvalues(sigma, epsilon);
  reconfigure(normal, cls, sigma, frame, tensor);
  return cls;
}

// Unit eigenvector of symmetric `a` for the simple eigenvalue `lambda`: the longest cross
// product of two rows of A - lambda I (they span the plane orthogonal to it).
Vec3 eigenvector_of(const Mat3& a, double lambda) {
  const Mat3 m = a - lambda * Mat3::Identity();
  const Vec3 c[3] = {m.row(0).cross(m.row(1)), m.row(0).cross(m.row(2)), m.row(1).cross(m.row(2))};
  int best = 0;
  for (int k = 1; k < 3; ++k)
    if (c[k].squaredNorm() > c[best].squaredNorm()) best = k;
  const double len = c[best].norm();
  return len > 0.0 ? Vec3(c[best] / len) : Vec3::Zero();
}

// Eq. 10 without the eigenvalues where they cannot but give "surface" (most vertices once the
// noise is down). With u = s2 + s3: S_su = s1 - s2 >= s1 - u, eps S_cr <= eps u and
// eps S_co <= eps u / 2, so s1 >= (1 + eps) u is enough. Two lower bounds on s1 and upper
// bounds on u from the invariant I2 = s1 s2 + s1 s3 + s2 s3 >= s1 u: (a) with trace 1,
// s1 >= 1/3, so u <= 3 I2 and s1 >= 1 - 3 I2, i.e. I2 <= 1 / (6 + 3 eps); (b) the Rayleigh
// quotient r = N^T A N of the vertex normal, s1 >= r, u <= I2 / r, so r^2 >= (1 + eps) I2
// (tight when N is near E1, as it is on the surface). The margins cover round-off.
bool provably_surface(double epsilon, const Vec3& normal, const SymTensor& a) {
  const double i2 = a.xx * a.yy - a.xy * a.xy + a.xx * a.zz - a.xz * a.xz + a.yy * a.zz - a.yz * a.yz;
  const double rayleigh = normal.dot(a * normal);
  return i2 <= (1.0 - 1e-9) / (6.0 + 3.0 * epsilon) ||
         rayleigh * rayleigh * (1.0 - 1e-9) >= (1.0 + epsilon) * i2 + 1e-15;
}

// What the iterations need of Eq. 8-10 and 3.3 at a valid vertex that provably_surface does not
// settle: surface and corner vertices keep A (3.3), so only their eigenvalues (for the class)
// are needed, and those come in closed form; a crease vertex also needs E3 to rebuild A.
// Returns false when E3 cannot be had this way (then the caller decomposes A in full).
bool analyse_tensor_fast(double epsilon, const Vec3& normal, Mat3& tensor, Vec3& sigma, FeatureClass& cls) {
  Eigen::SelfAdjointEigenSolver<Mat3> solver;
  solver.computeDirect(tensor, Eigen::EigenvaluesOnly);
  const Vec3& ascending = solver.eigenvalues();
  for (int k = 0; k < 3; ++k) sigma[k] = std::max(ascending[2 - k], 0.0);
  cls = classify_eigenvalues(sigma, epsilon);
  if (cls != FeatureClass::kCrease) return true;
  const Vec3 e3 = eigenvector_of(tensor, ascending[0]);
  const Vec3 projected = normal - normal.dot(e3) * e3;
  const double len = projected.norm();
  if (e3.isZero(0.0) || len < 1e-12) return false;
  const Vec3 e1 = projected / len;
  const Vec3 e2 = e3.cross(e1);
  tensor.noalias() =
      sigma[0] * e1 * e1.transpose() + sigma[1] * e2 * e2.transpose() + sigma[2] * e3 * e3.transpose();
  return true;
}

}  // namespace

void compute_tensor_field_for_iterations(const TriMesh& mesh, const Adjacency& adj, double epsilon,
                                         int threads, TensorField& field) {
  compute_face_normals_and_corner_weights(mesh, threads, field.face_normals, field.corner_weights);
  parallel_for(mesh.vertex_count(), threads, [&](std::size_t v) {
    SymTensor& sym = field.sym_tensors[v];
    if (!accumulate_tensor_fast(adj, field, v, sym, field.vertex_normals[v])) {
      sym = SymTensor{};
      field.classes[v] = FeatureClass::kNone;
      return;
    }
    if (provably_surface(epsilon, field.vertex_normals[v], sym)) {
      field.classes[v] = FeatureClass::kSurface;  // A kept (3.3), no eigenvalues needed
      return;
    }
    Mat3 tensor = sym.full();
    Vec3 sigma;  // needed here only (3.3 at creases), not kept
    if (!analyse_tensor_fast(epsilon, field.vertex_normals[v], tensor, sigma, field.classes[v])) {
      Mat3 frame;
      field.classes[v] = analyse_tensor(epsilon, field.vertex_normals[v], tensor, sigma, frame);
    }
    if (field.classes[v] == FeatureClass::kCrease) sym = SymTensor::from(tensor);  // rebuilt by 3.3
  });
}

void compute_tensor_field(const TriMesh& mesh, const Adjacency& adj, double epsilon, int threads,
                          TensorField& field) {
  compute_face_normals(mesh, threads, field.face_normals);
  parallel_for(mesh.vertex_count(), threads, [&](std::size_t v) {
    Mat3& tensor = field.tensors[v];
    if (!accumulate_tensor(mesh, adj, field.face_normals, v, tensor, field.vertex_normals[v])) {
      field.eigenvalues[v].setZero();
      field.frames[v].setZero();
      field.classes[v] = FeatureClass::kNone;
      return;
    }
    field.classes[v] =
        analyse_tensor(epsilon, field.vertex_normals[v], tensor, field.eigenvalues[v], field.frames[v]);
  });
}

namespace {

// Measured on the dev corpus (bench/quality, mean crease-or-corner F1 of ntf against the clean
// mesh's dihedral features): no speck rule 60.2 %, at most 2 vertices 60.7, 4: 61.5, 8: 62.2, 16:
// 62.5, with the FanDisk sigma 0.2's crease recall 92.4 % at every size; 8 takes most of the gain
// and keeps shorter real creases than 16 would.
constexpr std::size_t kCreaseSpeckVertices = 8;

bool is_feature(FeatureClass c) { return c == FeatureClass::kCrease || c == FeatureClass::kCorner; }

// Per vertex, 1 where it is in a speck: a connected set (over mesh edges) of at most
// kCreaseSpeckVertices crease-or-corner vertices with no corner among them. Serial flood fill, O(V + E).
std::vector<uint8_t> find_crease_specks(const Adjacency& adj, const std::vector<FeatureClass>& classes) {
  const std::size_t n = classes.size();
  std::vector<uint8_t> speck(n, 0), seen(n, 0);
  std::vector<uint32_t> component;
  for (std::size_t start = 0; start < n; ++start) {
    if (seen[start] || classes[start] != FeatureClass::kCrease) continue;
    component.assign(1, static_cast<uint32_t>(start));
    seen[start] = 1;
    bool has_corner = false;
    for (std::size_t next = 0; next < component.size(); ++next) {
      const uint32_t v = component[next];
      has_corner = has_corner || classes[v] == FeatureClass::kCorner;
      for (uint32_t s = adj.neighbor_offsets[v]; s < adj.neighbor_offsets[v + 1]; ++s) {
        const uint32_t u = adj.neighbors[s];
        if (seen[u] || !is_feature(classes[u])) continue;
        seen[u] = 1;
        component.push_back(u);
      }
    }
    if (!has_corner && component.size() <= kCreaseSpeckVertices)
      for (uint32_t v : component) speck[v] = 1;
  }
  return speck;
}

}  // namespace

void drop_crease_specks(const TriMesh& mesh, const Adjacency& adj, const std::vector<Vec3>& face_normals,
                        double epsilon, int threads, VertexSaliency& out) {
  const std::vector<uint8_t> speck = find_crease_specks(adj, out.classes);
  parallel_for(mesh.vertex_count(), threads, [&](std::size_t v) {
    if (!speck[v]) return;
    Mat3 tensor, frame;
    Vec3 normal, sigma;
    accumulate_tensor(mesh, adj, face_normals, v, tensor, normal);
    analyse_tensor(epsilon, normal, tensor, sigma, frame);
    out.classes[v] = FeatureClass::kSurface;
    out.directions[v] = frame.col(0);
  });
}

VertexSaliency compute_saliency(const TriMesh& mesh, const Adjacency& adj, double epsilon, int threads,
                                std::vector<Vec3>& face_normals) {
  face_normals.resize(mesh.face_count());
  compute_face_normals(mesh, threads, face_normals);
  VertexSaliency out;
  out.saliency.resize(mesh.vertex_count());
  out.classes.resize(mesh.vertex_count());
  out.directions.resize(mesh.vertex_count());
  parallel_for(mesh.vertex_count(), threads, [&](std::size_t v) {
    // The same steps as compute_tensor_field, one vertex at a time, keeping only the §5 output.
    Mat3 tensor, frame;
    Vec3 normal, sigma;
    out.directions[v].setZero();
    if (!accumulate_tensor(mesh, adj, face_normals, v, tensor, normal)) {
      out.saliency[v].setZero();
      out.classes[v] = FeatureClass::kNone;
      return;
    }
    const FeatureClass cls = analyse_tensor(epsilon, normal, tensor, sigma, frame);
    out.saliency[v] = Vec3(sigma[0] - sigma[1], sigma[1] - sigma[2], sigma[2]);
    out.classes[v] = cls;
    if (cls == FeatureClass::kSurface) out.directions[v] = frame.col(0);
    if (cls == FeatureClass::kCrease) out.directions[v] = frame.col(2);
  });
  drop_crease_specks(mesh, adj, face_normals, epsilon, threads, out);
  return out;
}

VertexSaliency compute_saliency(const TriMesh& mesh, double crease_angle_deg, int threads) {
  std::vector<Vec3> face_normals;
  return compute_saliency(mesh, build_adjacency(mesh, threads), crease_epsilon(crease_angle_deg), threads,
                          face_normals);
}

}  // namespace md
