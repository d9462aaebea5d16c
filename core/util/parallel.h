// parallel_for over an index range. Loops written with it are gathers: iteration i reads
// whatever it likes and writes only element i, so results depend neither on the thread count
// nor on how the range is split among the threads.
#pragma once

#include <cstddef>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace md {

// Runs body(i) for i in [0, count) on `threads` threads (0 = all available). Small ranges run
// serially: starting a team costs more than a few thousand cheap iterations.
template <typename Body>
void parallel_for(std::size_t count, int threads, Body&& body) {
#ifdef _OPENMP
  constexpr std::size_t kMinParallel = 2048;
  const int team = threads > 0 ? threads : omp_get_max_threads();
  if (team > 1 && count >= kMinParallel) {
    const long long n = static_cast<long long>(count);
    // Guided, not static: on a shared machine one core is often slower for a while, and equal
    // halves leave the other waiting at the barrier (3.7M ntf: 16.2 -> 14.4 s in a slow spell).
#pragma omp parallel for schedule(guided, 256) num_threads(team)
    for (long long i = 0; i < n; ++i) body(static_cast<std::size_t>(i));
    return;
  }
#else
  (void)threads;
#endif
  for (std::size_t i = 0; i < count; ++i) body(i);
}

// Number of threads parallel_for will use for a given request.
inline int resolved_thread_count(int threads) {
#ifdef _OPENMP
  return threads > 0 ? threads : omp_get_max_threads();
#else
  (void)threads;
  return 1;
#endif
}

}  // namespace md
