// When the rounds of `adaptive` stop (adaptive.cpp): the discrepancy principle's measure of the
// movement and its landing on the target, and the watches for rounds that diverge or drift.
#pragma once

#include <vector>

#include "mesh/adjacency.h"
#include "mesh/tri_mesh.h"

namespace md {
namespace adaptive {

// How the stop measures a move: its whole length, less `tangential` (0 to 1) of its part along
// the surface, across the vertex normals `normals` (read only where `tangential` > 0).
struct MoveMetric {
  const std::vector<Vec3>* normals = nullptr;
  double tangential = 0.0;
  double dot(const Vec3& a, const Vec3& b, std::size_t v) const {
    if (!(tangential > 0.0)) return a.dot(b);
    const Vec3& n = (*normals)[v];
    return a.dot(b) - tangential * (a.dot(b) - n.dot(a) * n.dot(b));
  }
};

// The RMS movement of the free vertices from `from` to `to`, in `metric`.
double rms_movement(const std::vector<Vec3>& from, const std::vector<Vec3>& to, const Adjacency& adj,
                    const MoveMetric& metric);

// The last step overshot the discrepancy target: go back along it to the point whose RMS
// movement from `input` is the target. Along the step p(t) = before + t (after - before), the
// mean squared movement over the free vertices is a t^2 + b t + c; its root in (0, 1] is t.
void land_on_target(const std::vector<Vec3>& input, const std::vector<Vec3>& before, double target,
                    const Adjacency& adj, const MoveMetric& metric, std::vector<Vec3>& positions);

// The correlation between each free vertex's removal along its normal in `normals` (from - to)
// and the mean removal of its 1-ring, about the mean removal: negative where the rounds took
// noise away, positive where they took a shape that is smooth at the ring's scale.
double removal_correlation(const std::vector<Vec3>& from, const std::vector<Vec3>& to,
                           const std::vector<Vec3>& normals, const Adjacency& adj);

// The share (0 to 1) of the discrepancy target to keep after a first round whose removal had
// `correlation` (removal_correlation), on a mesh `sharp` (0 to 1) far with sharp bends
// (CurvedShares::sharp): 1 where that round took noise alone or the mesh has no sharp bend, less
// where it also took a shape smooth at the ring's scale (adaptive_stop.cpp says how much).
double white_share_of_target(double correlation, double sharp);

// Rounds whose steps grow (adaptive_stop.cpp says when).
class DivergenceWatch {
 public:
  // After a round that took `step` from `before` to `positions`: true when the rounds diverge,
  // with `positions` set back to those after the smallest step.
  bool diverged(double step, const std::vector<Vec3>& before, std::vector<Vec3>& positions);

 private:
  double smallest_ = 0;
  int rounds_ = 0, rising_ = 0;
  bool saved_ = false;
  std::vector<Vec3> best_;
};

// Rounds whose movement grows at a steady rate (adaptive_stop.cpp says when).
class DriftWatch {
 public:
  // After a round, with the RMS movement from the start: true when the rounds drift.
  bool drifting(double movement, double noise);

 private:
  std::vector<double> movement_;
};

}  // namespace adaptive
}  // namespace md
