// parallel_for over an index range. Loops written with it are gathers: iteration i reads
// whatever it likes and writes only element i, so results depend neither on the thread count
// nor on how the range is split among the threads.
#pragma once

#include <cstddef>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace md {

// Runs body(i) for i in [0, count) on `threads` threads (0 = all available). Ranges shorter than
// `min_parallel` run serially: starting a team costs more than a few thousand cheap iterations.
template <typename Body>
void parallel_for(std::size_t count, int threads, Body&& body, std::size_t min_parallel = 2048) {
#ifdef _OPENMP
  const int team = threads > 0 ? threads : omp_get_max_threads();
  if (team > 1 && count >= min_parallel) {
    const long long n = static_cast<long long>(count);
    // Guided, not static: on a shared machine one core is often slower for a while, and equal
    // halves leave the other waiting at the barrier (3.7M ntf: 16.2 -> 14.4 s in a slow spell).
#pragma omp parallel for schedule(guided, 256) num_threads(team)
    for (long long i = 0; i < n; ++i) body(static_cast<std::size_t>(i));
    return;
  }
#else
  (void)threads;
  (void)min_parallel;
#endif
  for (std::size_t i = 0; i < count; ++i) body(i);
}

// Sum of term(i) for i in [0, count), the same to the last bit for any thread count: fixed
// blocks of kBlock terms are summed in order, in parallel, and the block sums then in order.
// term(i) is called once for each i and, like a parallel_for body, may write element i.
template <typename Term>
double parallel_sum(std::size_t count, int threads, Term&& term) {
  constexpr std::size_t kBlock = 1024;
  std::vector<double> block_sums((count + kBlock - 1) / kBlock);
  const auto sum_block = [&](std::size_t b) {
    double sum = 0.0;
    const std::size_t end = count < (b + 1) * kBlock ? count : (b + 1) * kBlock;
    for (std::size_t i = b * kBlock; i < end; ++i) sum += term(i);
    block_sums[b] = sum;
  };
  parallel_for(block_sums.size(), threads, sum_block, 2);
  double total = 0.0;
  for (const double s : block_sums) total += s;
  return total;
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
