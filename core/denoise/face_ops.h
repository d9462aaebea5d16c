// Internal: what the normal-filtering methods share. Face centroids/areas/normals, the CSR of
// faces sharing a vertex with each face, bilateral face-normal filtering, and the vertex update
// from filtered normals of Sun et al. 2007.
#pragma once

#include <vector>

#include "denoise/run_control.h"
#include "mesh/adjacency.h"
#include "mesh/tri_mesh.h"

namespace md {

struct FaceGeometry {
  std::vector<Vec3> centroids, normals;  // normals unit, 0 for degenerate faces
  std::vector<double> areas;
};
void compute_face_geometry(const TriMesh& mesh, int threads, FaceGeometry& out);

// Faces sharing at least one vertex with face f (f itself excluded): ring[offsets[f]..offsets[f+1]).
struct FaceRing {
  std::vector<uint32_t> offsets, faces;
};
FaceRing build_face_ring(const TriMesh& mesh, const Adjacency& adj);

// Mean distance between centroids of faces that share an edge (the unit of the filters' sigmas).
double mean_adjacent_centroid_distance(const TriMesh& mesh, const FaceRing& ring, const FaceGeometry& g);

// n_f <- normalize(sum_g area_g Ws(|c_f - c_g|) Wr(|guide_f - guide_g|) n_g) over f and its
// neighbours (Zheng et al. 2011 Eq. 3; with guide = normals it is the plain bilateral filter).
void bilateral_normal_pass(const FaceRing& ring, const FaceGeometry& g, const std::vector<Vec3>& guide, double sigma_c,
                           double sigma_s, int threads, const std::vector<Vec3>& normals_in, std::vector<Vec3>& normals_out);

// One vertex update towards the planes of the filtered normals (Sun et al. 2007):
// V_i += (1/|F_i|) sum_{f in F_i} n_f (n_f . (c_f - V_i)); fixed vertices do not move.
void vertex_update_from_normals(TriMesh& mesh, const Adjacency& adj, const std::vector<Vec3>& face_normals, int threads);

// A DenoiseResult of a method other than ntf; denoise() adds the §5 saliency.
DenoiseResult finish_result(TriMesh mesh, std::vector<double> convergence, double seconds);

}  // namespace md

namespace md {
// Mean |after_i - before_i| (the c_n series of every method).
double mean_displacement(const std::vector<Vec3>& before, const std::vector<Vec3>& after);
}  // namespace md
