// Meshes the tests build themselves, seeded noise, and the optional ../shared data folder.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "mesh/tri_mesh.h"

namespace md::test {

// Octahedron with each face split `levels` times into 4 (no projection: flat faces, sharp
// edges). levels = 4 gives the paper's Fig. 1 mesh: |V| = 1026, |F| = 2048.
TriMesh subdivided_octahedron(int levels);

// Axis-aligned cube [-1,1]^3, every face an n x n grid of quads split into triangles.
TriMesh grid_cube(int n);

// Torus with major radius R, minor radius r, `u` x `v` vertices.
TriMesh torus(double R, double r, int u, int v);

// Every vertex moved by sigma * mean_edge * N(0,1) along a uniformly random direction (the
// corpus noise model of METRICS.md), from a fixed seed.
TriMesh add_noise(const TriMesh& mesh, double sigma_rel, uint32_t seed);

// The shared data folder (MESHDENOISE_SHARED_DIR, else ../shared beside the repository), or
// empty when it is absent: tests that need it skip with a message.
std::filesystem::path shared_dir();

std::string read_file(const std::filesystem::path& path);
void write_file(const std::filesystem::path& path, const std::string& bytes);

// Runs a command, returns its exit status and stdout.
int run_command(const std::string& command, std::string* output = nullptr);

// The repository root (for tests/tools and node_modules).
std::filesystem::path source_dir();

}  // namespace md::test

#define MD_SKIP_WITHOUT_SHARED()                                                               \
  do {                                                                                         \
    if (::md::test::shared_dir().empty()) GTEST_SKIP() << "../shared is absent: skipping a test that reads it"; \
  } while (0)
