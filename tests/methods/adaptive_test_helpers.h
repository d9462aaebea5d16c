// What the tests of the adaptive method share (tests/methods/test_adaptive*.cpp).
#pragma once

#include <gtest/gtest.h>

#include <cmath>

#include "denoise/adaptive.h"
#include "eval/metrics.h"
#include "helpers.h"

namespace md::test {

// add_noise moves each vertex by sigma_rel x mean edge x N(0,1) along a random direction, so
// the part along the normal has deviation sigma_rel x mean edge / sqrt(3).
inline double normal_part_of_noise(const TriMesh& clean, double sigma_rel) {
  return sigma_rel * mean_edge_length(clean) / std::sqrt(3.0);
}

inline double rms_distance(const TriMesh& a, const TriMesh& b) {
  double sum = 0.0;
  for (std::size_t v = 0; v < a.vertex_count(); ++v) sum += (a.positions[v] - b.positions[v]).squaredNorm();
  return std::sqrt(sum / static_cast<double>(a.vertex_count()));
}

// The method's output on `input` with `options` (its defaults unless given), and with one of its
// parts switched off as well.
struct WithAndWithout {
  TriMesh with, without;
};
inline WithAndWithout run_with_and_without(const TriMesh& input, bool AdaptiveOptions::*part,
                                           const AdaptiveOptions& options = {}) {
  AdaptiveOptions without = options;
  without.*part = false;
  auto a = denoise_adaptive(input, options, {}), b = denoise_adaptive(input, without, {});
  EXPECT_TRUE(a.ok()) << a.status().message();
  EXPECT_TRUE(b.ok()) << b.status().message();
  if (!a.ok() || !b.ok()) return {};
  return {std::move(a).value().mesh, std::move(b).value().mesh};
}

// The quality figures, against `clean`, of the noisy input and of both runs of
// run_with_and_without.
struct QualityWithAndWithout {
  QualityFigures input, with, without;
};
inline QualityWithAndWithout quality_with_and_without(const TriMesh& clean, const TriMesh& noisy,
                                                      bool AdaptiveOptions::*part,
                                                      const AdaptiveOptions& options = {}) {
  const WithAndWithout runs = run_with_and_without(noisy, part, options);
  return {evaluate_quality(noisy, clean), evaluate_quality(runs.with, clean),
          evaluate_quality(runs.without, clean)};
}

}  // namespace md::test
