// What every denoising method shares: how it reports progress, how it is cancelled, how many
// threads it may use, and the shape of its result.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "mesh/tri_mesh.h"

namespace md {

struct Progress {
  const char* stage = "";  // "denoise" during the iterations, "saliency" for the final pass
  int iteration = 0;       // iterations finished in this stage
  int total = 0;           // iterations this stage will run
};

struct RunControl {
  int threads = 0;                                  // worker threads; 0 = all cores
  std::function<void(const Progress&)> on_progress;  // called at least once per iteration; may be empty
  const std::atomic<bool>* cancel = nullptr;         // checked at least once per iteration; may be null

  bool cancelled() const { return cancel != nullptr && cancel->load(std::memory_order_relaxed); }
  void report(const char* stage, int iteration, int total) const {
    if (on_progress) on_progress(Progress{stage, iteration, total});
  }
};

// Feature class of a vertex (ALGORITHM.md §3.2 and §5); the byte values are the glTF
// `_FEATURE_CLASS` values.
enum class FeatureClass : uint8_t { kSurface = 0, kCrease = 1, kCorner = 2, kNone = 255 };

// Per-vertex output of ALGORITHM.md §5, computed on the output mesh.
struct VertexSaliency {
  std::vector<Vec3> saliency;          // (S_Su, S_Cr, S_Co) of Eq. 9, without epsilon
  std::vector<FeatureClass> classes;   // Eq. 10 with the run's crease angle
  std::vector<Vec3> directions;        // surface: normal E1; crease: E3; corner/none: 0
};

struct StageSeconds {
  double tensors = 0;    // face normals, tensors (7), eigen-decomposition (8), classes (10), 3.3
  double edges = 0;      // l, l_perp, rho per directed edge
  double smoothing = 0;  // tensor smoothing (17)-(18)
  double update = 0;     // vertex update (4.6)
  double saliency = 0;   // §5 on the output mesh
  double total = 0;

  StageSeconds& operator+=(const StageSeconds& s) {
    tensors += s.tensors, edges += s.edges, smoothing += s.smoothing, update += s.update;
    saliency += s.saliency, total += s.total;
    return *this;
  }
};

struct DenoiseResult {
  TriMesh mesh;                     // same triangles and vertex order as the input
  VertexSaliency saliency;          // of `mesh`
  std::vector<double> convergence;  // c_n per iteration (Fig. 12): mean vertex displacement
  int iterations_run = 0;
  StageSeconds seconds;
};

}  // namespace md
