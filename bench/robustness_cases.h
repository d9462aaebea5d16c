// The cases of bench/robustness: families of meshes and noise where feature-preserving filters
// fail (quality issue, round 2), each generated here from its own description, plus the bunny
// and the FanDisk sources of ../shared where they are present.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "mesh/tri_mesh.h"

namespace md::bench {

struct RobustnessCase {
  std::string family;  // what kind of failure the case probes
  std::string mesh;    // the clean shape
  std::string noise;   // the noise model and level
  TriMesh clean, noisy;
};

// A sphere of 8 * 4^levels triangles, its radius modulated by low-frequency bumps of relative
// height `bump`: coarse organic detail, most vertices near a dihedral over 30 degrees when coarse.
TriMesh bumpy_sphere(int levels, double bump);

// An L-shaped block of three unit cubes, each face an n x n grid: convex and concave creases and
// corners (one of them a saddle-like corner inside the L).
TriMesh l_block(int n);

// Each vertex displaced by a 3D Gaussian (independent per axis) whose root-mean-square length is
// sigma_rel * mean edge: isotropic noise, its size as the corpus model's, its length not fixed.
TriMesh add_isotropic_noise(const TriMesh& mesh, double sigma_rel, uint32_t seed);

// Every case; `shared_data` is ../shared/data. Cases whose source is absent are left out, each
// named in `skipped`. The noise of the k-th case is drawn with seed first_seed + k (the bench's
// own figures are those of first_seed 7; others give the same cases with other noise).
std::vector<RobustnessCase> robustness_cases(const std::filesystem::path& shared_data,
                                             std::vector<std::string>& skipped, uint32_t first_seed = 7);

}  // namespace md::bench
