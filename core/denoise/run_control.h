// What every denoising method shares: how it reports progress, how it is cancelled, how many
// threads it may use, and the shape of its result.
#pragma once

#include <atomic>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "mesh/tri_mesh.h"
#include "mesh/vertex_saliency.h"

namespace md {

struct Progress {
  const char* stage = "";  // "denoise" during the iterations, "saliency" for the final pass
  int iteration = 0;       // iterations finished in this stage
  int total = 0;           // iterations this stage will run
};

struct RunControl {
  int threads = 0;                                   // worker threads; 0 = all cores
  std::function<void(const Progress&)> on_progress;  // called at least once per iteration; may be empty
  const std::atomic<bool>* cancel = nullptr;         // checked at least once per iteration; may be null

  bool cancelled() const { return cancel != nullptr && cancel->load(std::memory_order_relaxed); }
  void report(const char* stage, int iteration, int total) const {
    if (on_progress) on_progress(Progress{stage, iteration, total});
  }
};

// Time one named stage of a method took (for ntf: "tensors", "edges", "smoothing", "update"),
// summed over its iterations.
struct StageTime {
  std::string name;
  double seconds = 0;
};

// Adds `seconds` to the stage called `name`, appending it when `stages` has none of that name.
inline void add_stage_time(std::vector<StageTime>& stages, std::string_view name, double seconds) {
  for (StageTime& s : stages)
    if (s.name == name) {
      s.seconds += seconds;
      return;
    }
  stages.push_back({std::string(name), seconds});
}

struct DenoiseResult {
  TriMesh mesh;                     // same triangles and vertex order as the input
  VertexSaliency saliency;          // of `mesh`
  std::vector<double> convergence;  // c_n per iteration (Fig. 12): mean vertex displacement
  int iterations_run = 0;
  std::vector<StageTime> stages;  // the method's own stages, then "saliency"
  double seconds = 0;             // the whole run
};

}  // namespace md
