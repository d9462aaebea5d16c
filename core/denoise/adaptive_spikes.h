// Internal to the adaptive method (adaptive.cpp): the impulse pre-pass, which takes spikes back
// onto the surface around them before the filter, whose range weight would keep them (it sees a
// spike's faces as a feature).
#pragma once

#include <cstddef>

#include "denoise/adaptive.h"
#include "denoise/run_control.h"
#include "mesh/adjacency.h"
#include "mesh/tri_mesh.h"

namespace md {
namespace adaptive {

// The noise the spikes are measured in.
struct SpikeNoise {
  double noise;      // along the normal, in length units, as estimate_normal_noise gives it
  double floor;      // the least noise a search works in (the estimate can fall to 0)
  NoiseParts parts;  // how the noise is estimated again once spikes are gone
};

// Moves every spike, a vertex far off the surface its surroundings continue (in deviations of
// the noise), onto that surface; a pair of neighbouring spikes, off to the same side, counts as
// one. Spikes inflate the noise estimate they are measured in, so the search runs again in the
// estimate without those found while that estimate falls. Jacobi passes, each vertex writing
// only its own move, so the result does not depend on `control.threads`. Returns the number of
// moves; when `control` cancels, the passes stop where they are (the caller sees the cancel).
std::size_t remove_spikes(TriMesh& mesh, const Adjacency& adj, const SpikeNoise& noise,
                          const RunControl& control);

}  // namespace adaptive
}  // namespace md
