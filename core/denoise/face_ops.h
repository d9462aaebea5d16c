// Internal: what the normal-filtering methods share. Face centroids/areas/normals, the CSR of
// faces sharing a vertex with each face, bilateral face-normal filtering, and the vertex update
// from filtered normals of Sun et al. 2007.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include "denoise/run_control.h"
#include "mesh/adjacency.h"
#include "mesh/tri_mesh.h"
#include "util/parallel.h"

namespace md {

using Vec4 = Eigen::Vector4d;

struct FaceGeometry {
  std::vector<Vec3> centroids, normals;  // normals unit, 0 for degenerate faces
  std::vector<double> areas;
};
void compute_face_geometry(const TriMesh& mesh, int threads, FaceGeometry& out);

// Faces sharing at least one vertex with face f (f itself excluded): ring[offsets[f]..offsets[f+1]),
// sorted. The relation is symmetric, and `twins[s]` is the slot of f in the ring of faces[s]
// (build_face_ring fills it; a ring built otherwise leaves it empty).
struct FaceRing {
  std::vector<uint32_t> offsets, faces, twins;
};
FaceRing build_face_ring(const TriMesh& mesh, const Adjacency& adj);

// Mean distance between centroids of faces that share an edge (the unit of the filters' sigmas).
double mean_adjacent_centroid_distance(const TriMesh& mesh, const FaceRing& ring, const FaceGeometry& g);

// What bilateral_normal_pass writes besides its output, kept by the caller across passes so that
// no pass allocates: area_g n_g per face and the weight of each ring slot.
struct BilateralBuffers {
  std::vector<Vec3> area_normals;
  std::vector<double> pair_weights;
};

// The bilateral filter's weights: Gaussians of sigma_c on the centroid distance and of sigma_s
// on the normal (guide) difference, and a normal difference beyond which a pair has no weight
// at all (none by default: the published filters have none). A pair with a face marked in
// `on_plane` (see mark_faces_on_plane) is cut already beyond plane_max_normal_distance.
struct BilateralKernel {
  double sigma_c = 1.0;
  double sigma_s = 0.35;
  double max_normal_distance = std::numeric_limits<double>::infinity();
  const std::vector<uint8_t>* on_plane = nullptr;  // per face; none: every pair as above
  double plane_max_normal_distance = std::numeric_limits<double>::infinity();
};

// agreement[f] = the share of f's ring neighbours whose normals lie within `max_distance` of
// f's (0 for a face without neighbours).
void ring_agreement(const FaceRing& ring, const std::vector<Vec3>& normals, double max_distance, int threads,
                    std::vector<double>& agreement);

// on_plane[f] = 1 where agreement[f] >= `min_share`: f lies on a plane up to what the distance
// of the agreement allows.
void mark_faces_on_plane(const std::vector<double>& agreement, double min_share, int threads,
                         std::vector<uint8_t>& on_plane);

// n_f <- normalize(sum_g area_g Ws(|c_f - c_g|) Wr(|guide_f - guide_g|) n_g) over f and its
// neighbours (Zheng et al. 2011 Eq. 3; with guide = normals it is the plain bilateral filter).
// Ws Wr is symmetric in f and g: with the ring's twins, each pair's is computed once and
// written to both of its slots.
void bilateral_normal_pass(const FaceRing& ring, const FaceGeometry& g, const std::vector<Vec3>& guide,
                           const BilateralKernel& kernel, int threads, const std::vector<Vec3>& normals_in,
                           std::vector<Vec3>& normals_out, BilateralBuffers& buffers);

// What vertex_update_from_normals writes besides the mesh, kept by the caller across passes so
// that no pass allocates: each face's plane (unit normal, offset n . centroid) and the next
// positions.
struct VertexUpdateBuffers {
  std::vector<Vec4> planes;
  std::vector<Vec3> next;
};

// One vertex update towards the planes of the filtered normals (Sun et al. 2007):
// V_i += (1/|F_i|) sum_{f in F_i} n_f (n_f . (c_f - V_i)); the vertices `held` (adj.fixed, or a
// method's own choice) do not move. Each face's plane is computed once per pass, not once per
// corner.
void vertex_update_from_normals(TriMesh& mesh, const Adjacency& adj, const std::vector<uint8_t>& held,
                                const std::vector<Vec3>& face_normals, int threads,
                                VertexUpdateBuffers& buffers);

// What the normal filters set up once: adjacency, face ring, face geometry of the input, and
// the mean distance between centroids of edge-adjacent faces (the unit of their sigmas).
struct FilterSetup {
  Adjacency adj;
  FaceRing ring;
  FaceGeometry geometry;
  double unit = 1.0;
};
FilterSetup prepare_filter(const TriMesh& mesh, int threads);

// `iterations` explicit Jacobi steps: each recomputes the face geometry, sets
// next[i] = moved(i, geometry) for every free vertex, records c_n and reports progress.
template <typename Moved>
Status explicit_steps(TriMesh& mesh, const Adjacency& adj, int iterations, const RunControl& control,
                      int& step, int total, std::vector<double>& convergence, Moved moved);

// A DenoiseResult of a method other than ntf; denoise() adds the §5 saliency.
DenoiseResult finish_result(TriMesh mesh, std::vector<double> convergence, double seconds);

}  // namespace md

namespace md {
// Mean |after_i - before_i| (the c_n series of every method).
double mean_displacement(const std::vector<Vec3>& before, const std::vector<Vec3>& after);

template <typename Moved>
Status explicit_steps(TriMesh& mesh, const Adjacency& adj, int iterations, const RunControl& control,
                      int& step, int total, std::vector<double>& convergence, Moved moved) {
  FaceGeometry g;
  std::vector<Vec3> next(mesh.vertex_count());
  for (int it = 0; it < iterations; ++it) {
    if (control.cancelled()) return Cancelled();
    compute_face_geometry(mesh, control.threads, g);
    parallel_for(mesh.vertex_count(), control.threads,
                 [&](std::size_t i) { next[i] = adj.fixed[i] ? mesh.positions[i] : moved(i, g); });
    convergence.push_back(mean_displacement(mesh.positions, next));
    mesh.positions.swap(next);
    control.report("denoise", ++step, total);
  }
  return Status::Ok();
}
}  // namespace md
