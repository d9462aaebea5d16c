// Internal to the adaptive method (adaptive.cpp): the return of the bends the rounds made at the
// tips of a smooth mesh. Where the faces of a ring bend 30-75 degrees from each other and no two
// agree on a plane (the tips of a coarse mesh Loop-subdivided), the bilateral filter pulls half
// of them to each side and makes a wedge of a tip: on the bench's subdivided bunny a 60 degree
// edge came out at about 100, and the crease error rose from 5.00 to 14.95 deg at sigma 0.05.
// The noise cannot explain such a growth; the input's own bends are the best guess there is.
#pragma once

#include <cstddef>
#include <vector>

#include "denoise/face_ops.h"
#include "mesh/adjacency.h"
#include "mesh/tri_mesh.h"

namespace md {
namespace adaptive {

// What return_grown_bends reads besides the mesh.
struct BendReturnInput {
  const std::vector<Vec3>* from;  // the positions the rounds started from
  const FaceRing* ring;           // faces sharing a vertex with each face
  double noise;                   // along the normal, in length units (estimate_normal_noise)
  double unit;                    // the mean distance between centroids of edge-adjacent faces
  int vertex_passes;              // vertex updates per round of the return
};

// Finds the interior edges whose dihedral angle grew from `from` to `mesh` by more than the noise
// explains, at faces whose neighbours did not agree with them on a plane in the input, and the
// edges beside them that grew too; the faces of those edges take their input normals as the
// targets of vertex updates (adj.fixed held), so that the vertices reconcile the two sets of
// planes without spikes. Nothing is done where the noise is too high for the input's bends to be
// evidence. Serial over edges and Jacobi over vertices: the result does not depend on `threads`.
// `g` and `buffers` are scratch. Returns the number of faces whose input normals were taken.
std::size_t return_grown_bends(const BendReturnInput& in, const Adjacency& adj, int threads, FaceGeometry& g,
                               VertexUpdateBuffers& buffers, TriMesh& mesh);

}  // namespace adaptive
}  // namespace md
