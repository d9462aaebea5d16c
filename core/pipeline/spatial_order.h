// Renumbering a mesh for locality before it is denoised. Scanners and subdividers write vertices
// in orders whose neighbours lie far apart in memory (a Loop-subdivided bunny: a mean index
// distance of 650,000 along an edge), and every gather of the methods then misses the cache;
// renumbered breadth first the same mesh runs several times faster. The methods' results do not
// depend on the numbering beyond the order of floating-point sums.
#pragma once

#include "mesh/weld.h"

namespace md {

// The mean index distance between the ends of a triangle's edges: about 1-300 for a mesh
// written row by row or sorted, n / 3 for a shuffled one.
double mean_edge_index_distance(const TriMesh& mesh);

// Renumbers `welded`'s vertices breadth first over its edges, and its triangles by their first
// vertex, when its own order is far from local (a mean index distance along edges over 4096), and
// composes its `to_welded`, so that scatter_to_original still maps results to the file's own
// vertices. A mesh in a good order already is left as it is.
void sort_spatially(WeldedMesh& welded);

}  // namespace md
