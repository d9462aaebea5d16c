// Procedural meshes for tests, benchmarks and demos: shapes with known geometry (sharp edges,
// flat faces, smooth curvature) and the corpus noise model.
#pragma once

#include <cstdint>

#include "mesh/tri_mesh.h"

namespace md::shapes {

// Octahedron with each face split `levels` times into 4 (no projection: flat faces, sharp
// edges). levels = 4 gives the paper's Fig. 1 mesh: |V| = 1026, |F| = 2048.
TriMesh subdivided_octahedron(int levels);

// `mesh` after `levels` rounds of Loop subdivision (each triangle into four; new edge points
// 3/8 (a + b) + 1/8 (c + d), old vertices moved by Loop's valence weights; on a boundary, edge
// midpoints and the 1/8 3/4 1/8 rule). Each round keeps the old vertices first and appends one per
// edge, in the order of the edges' end points, as subdividers write them: neighbours far apart in
// the arrays, the order of a scanned or subdivided file. An edge of more than two triangles is
// treated as a boundary edge.
TriMesh loop_subdivided(const TriMesh& mesh, int levels);

// Axis-aligned cube [-1,1]^3, every face an n x n grid of quads split into triangles
// (12 n^2 triangles).
TriMesh grid_cube(int n);

// The square [-1,1]^2 as an n x n grid (n even), its half x > 0 turned up about the y axis by
// `fold_deg`: an open sheet with one sharp fold that the boundary crosses at both ends.
TriMesh folded_sheet(int n, double fold_deg);

// A closed cylinder of radius 1 and length `length`: `around` x `rings` long thin side triangles
// and fan-triangulated caps (sharp circular rims).
TriMesh capped_cylinder(int around, int rings, double length);

// A closed cone of base radius 1 and height 1: its apex a corner of `around` triangles, `rings`
// rings of side triangles and a fan-triangulated base (a sharp circular rim of 135 degrees between
// the normals, the base's faces far larger than the side's).
TriMesh cone(int around, int rings);

// A closed prism of length 2 over a star of `tips` points (radius 1, the notches between them at
// radius `inner`), each straight side between a tip and a notch `per_side` faces wide, `rings`
// rings along, fan-triangulated caps. With 12 tips and inner 0.7 the tips bend the normals by
// 122 degrees, past a right angle, and the notches by 92.
TriMesh star_prism(int tips, int per_side, int rings, double inner);

// The grid cube (n per side) with the corner x + y + z > plane cut off flat (plane in (1, 3)):
// three corners of non-square angles where the cut meets the cube, beside the cube's own square
// corners; the nearer plane is to 3, the smaller the cut.
TriMesh cut_corner_cube(int n, double plane);

// Torus with major radius R, minor radius r, `u` x `v` vertices.
TriMesh torus(double R, double r, int u, int v);

// The octahedron of `levels` projected onto the unit sphere, with six round bumps at the ends of
// the axes: the radius grows by `height` x exp(-a^2 / (2 width^2)) at an angle of a radians
// from each axis. Smooth and bent at every edge; a narrow width makes tight bumps.
TriMesh bumped_sphere(int levels, double height, double width);

// Every vertex moved by sigma_rel * mean edge * N(0,1) along a uniformly random direction (the
// corpus noise model of METRICS.md), from a fixed seed.
TriMesh add_noise(const TriMesh& mesh, double sigma_rel, uint32_t seed);

// Every vertex moved by sigma_rel * mean edge * N(0,1) along its own (area-weighted) normal.
TriMesh add_normal_noise(const TriMesh& mesh, double sigma_rel, uint32_t seed);

// Impulse noise: each vertex, with probability `fraction`, pushed by amplitude_rel * mean edge
// along +- its normal (either sign equally likely).
TriMesh add_spikes(const TriMesh& mesh, double fraction, double amplitude_rel, uint32_t seed);

}  // namespace md::shapes
