// Internal to the adaptive method (adaptive.cpp): the faces on one side of a fold that the
// range cutoff's floor lets through, which the plane cut then holds to their own side, and the
// repair of faces that the noise folded over.
#pragma once

#include <cstdint>
#include <vector>

#include "denoise/face_ops.h"
#include "mesh/adjacency.h"
#include "mesh/tri_mesh.h"

namespace md {
namespace adaptive {

// A face along a fold that follows the mesh's edges has half its ring on the other side, so it
// is not on a plane (kPlaneShare), and where the fold bends less than the range cutoff's floor
// (52 degrees: a sheet folded 45 degrees) it averages that side in and the rounds round the
// fold off. Marks in `on_plane` each face f that sits on one side of such a fold:
//  - at least half its ring agrees with it within `noise_distance` (`agreement`, ring_agreement
//    at that distance), and three faces or more do not;
//  - those others agree with their mean normal m within the noise distance, and each of them
//    has half its own ring or more agreeing with it: they are a side too, not a band;
//  - m is bent from f by more than 1.5 noise distances, more than noise puts between faces;
//  - in `input_normals` (the rounds' first normals), f came in at most half as far from its own
//    side as from m, and so did half the others or more from m than from f's side: the two sides
//    were there in the input, and the rounds did not make them by pulling the band of triangles
//    that a crease crossing the mesh's edges at a slant bends between two planes onto one side.
// Each face writes only its own mark.
void mark_fold_sides(const FaceRing& ring, const std::vector<Vec3>& normals,
                     const std::vector<Vec3>& input_normals, const std::vector<double>& agreement,
                     double noise_distance, int threads, std::vector<uint8_t>& on_plane);

// Moves the free vertices of folded faces (a normal turned by more than 90 degrees from the side
// its ring agrees on, with no side of its own) along the surface until none is folded, up to
// 10 Jacobi passes; `g` is left holding the last pass's geometry.
void unfold_faces(const Adjacency& adj, const FaceRing& ring, int threads, FaceGeometry& g, TriMesh& mesh);

}  // namespace adaptive
}  // namespace md
