// Meshes the tests build themselves, seeded noise, and the optional ../shared data folder.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "mesh/shapes.h"

namespace md::test {

using shapes::add_noise;
using shapes::grid_cube;
using shapes::subdivided_octahedron;
using shapes::torus;

// The shared data folder (MESHDENOISE_SHARED_DIR, else ../shared beside the repository), or
// empty when it is absent: tests that need it skip with a message.
std::filesystem::path shared_dir();

std::string read_file(const std::filesystem::path& path);
void write_file(const std::filesystem::path& path, const std::string& bytes);

// Runs a command, returns its exit status and stdout.
int run_command(const std::string& command, std::string* output = nullptr);

// max_i |a_i - b_i| over the bounding-box diagonal of `a` (same vertex count and order).
double max_deviation_over_diagonal(const TriMesh& a, const TriMesh& b);

// The repository root (for tests/tools and node_modules).
std::filesystem::path source_dir();

// The query of a job that runs exactly `iterations` iterations, for tests that need a job to
// last (to cancel it, kill its replica, keep a worker busy): ntf runs every iteration asked for,
// where the default method stops by itself once the noise is gone.
inline std::string fixed_length_query(int iterations) {
  return "?method=ntf&iterations=" + std::to_string(iterations);
}

}  // namespace md::test

#define MD_SKIP_WITHOUT_SHARED()                                            \
  do {                                                                      \
    if (::md::test::shared_dir().empty())                                   \
      GTEST_SKIP() << "../shared is absent: skipping a test that reads it"; \
  } while (0)
