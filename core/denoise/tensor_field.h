// Per-vertex normal tensors and their classification (ALGORITHM.md §1-§3): the stage that the
// denoiser runs every iteration and the saliency output (§5) runs once on the result.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "denoise/run_control.h"
#include "denoise/sym_tensor.h"
#include "mesh/adjacency.h"
#include "mesh/tri_mesh.h"
#include "util/first_touch.h"

namespace md {

// Flat per-element arrays, sized once and reused by every iteration (no allocation in the loop).
struct TensorField {
  std::vector<Vec3> face_normals;  // N^f_k, (0,0,0) for a degenerate face
  UnfilledVector<double>
      corner_weights;  // Max weight of face f at its corner k in slot 3f + k, 0 = none (optimised only)
  std::vector<Vec3> vertex_normals;       // N^v_i (Max-weighted), (0,0,0) for an invalid vertex
  UnfilledVector<Mat3> tensors;           // A_i (Eq. 7, normalised, reconfigured by 3.3); 0 if invalid
  UnfilledVector<SymTensor> sym_tensors;  // the same A_i, six entries each (the optimised iterations)
  std::vector<Vec3> eigenvalues;          // sigma1 >= sigma2 >= sigma3 >= 0 (Eq. 8)
  std::vector<Mat3> frames;               // columns E1 E2 E3 after reconfiguration (3.3)
  std::vector<FeatureClass> classes;      // Eq. 10; kNone for an invalid vertex

  void resize(std::size_t vertices, std::size_t faces);  // straightforward: not sym_tensors, corner_weights
  void resize_for_iterations(std::size_t vertices,
                             std::size_t faces);  // optimised: no tensors, eigenvalues, frames
};

// Eq. 7-11 and 3.3 for every vertex of `mesh` with classification weight `epsilon`.
void compute_tensor_field(const TriMesh& mesh, const Adjacency& adj, double epsilon, int threads,
                          TensorField& field);

// The same tensors (into sym_tensors) and classes as compute_tensor_field, for the denoising
// iterations, which use nothing else: no eigenvalues where an invariant already shows the
// vertex is surface, else in closed form (Eigen's computeDirect; not kept), and E3
// only at crease vertices, where 3.3 rebuilds A; no frames. Several times faster than the full
// iterative decomposition, within round-off of it (tested).
void compute_tensor_field_for_iterations(const TriMesh& mesh, const Adjacency& adj, double epsilon,
                                         int threads, TensorField& field);

// Eigen-decomposition of a symmetric 3x3 tensor, eigenvalues descending and clamped at 0;
// the columns of `frame` are the matching unit eigenvectors E1 E2 E3.
void decompose_tensor(const Mat3& tensor, Vec3& eigenvalues, Mat3& frame);

// Eq. 10: argmax{S_Su, eps S_Cr, eps S_Co}, ties to the first (surface, crease, corner).
FeatureClass classify_eigenvalues(const Vec3& sigma, double epsilon);

// A crease of a few vertices (at most 8, connected over mesh edges) with no corner in it is a
// speck of noise on a smooth region, not a feature: creases run on along edges, and corners end
// them. Such vertices become surface, with the surface direction (E1) of their tensor;
// `face_normals` are the mesh's unit face normals. (On the FanDisk at sigma 0.2, ntf's crease
// precision 74.4 -> 83.9 % at the same recall.)
void drop_crease_specks(const TriMesh& mesh, const Adjacency& adj, const std::vector<Vec3>& face_normals,
                        double epsilon, int threads, VertexSaliency& out);

// §5 output (saliency triple, class and principal direction per vertex) with the adjacency
// given, vertex by vertex (no per-vertex tensor or frame is kept, so
// this needs little memory beyond its output); `face_normals` is scratch space. Crease specks
// are then dropped (drop_crease_specks).
VertexSaliency compute_saliency(const TriMesh& mesh, const Adjacency& adj, double epsilon, int threads,
                                std::vector<Vec3>& face_normals);

// §5 for a whole mesh: builds adjacency and the raw tensor field of the mesh as it is.
VertexSaliency compute_saliency(const TriMesh& mesh, double crease_angle_deg, int threads = 0);

}  // namespace md
