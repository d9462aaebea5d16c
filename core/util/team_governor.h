// The team of each iteration of a method run that asked for all cores, on a machine it may share.
//
// A thread whose core another process takes holds the others at the end of every loop until it
// is back, a time slice later (milliseconds), so beside a busy process two threads can be slower
// than one (bench/speed --contended, from about 50k to 200k triangles). While it is not preempted
// (involuntary context switches), every iteration runs on all cores, as before. Once it is, the
// next iteration runs on one thread, which is kept for kHoldIterations if it was clearly faster
// (kOneThreadShare), and then all cores are timed again. The methods' results do not depend on
// the thread count, so the switching changes no output, only the time.
#pragma once

#include <chrono>

#include "util/parallel.h"

namespace md {

class TeamGovernor {
 public:
  // An iteration preempted at least this often, and this many times a second, is contended:
  // beside a busy process two threads were preempted 400-1000 times a second, quiet 30-40
  // (kernel threads and the like; 0-2 in an iteration of 17 ms).
  static constexpr long kMinPreemptions = 4;
  static constexpr double kPreemptionsPerSecond = 100.0;
  static constexpr int kHoldIterations = 8;
  // One thread is kept only when it took at most this share of all cores' time: single
  // iterations are noisy timings, and a large mesh gains from a shared second core.
  static constexpr double kOneThreadShare = 0.95;

  // `requested`: the run's thread count; 0 (all `cores`) is governed, any other is kept as it is.
  TeamGovernor(int requested, int cores);
  explicit TeamGovernor(int requested) : TeamGovernor(requested, resolved_thread_count(0)) {}

  // Threads for the next iteration: all cores, or 1 while one thread measured faster.
  int team() const { return team_; }

  // After each iteration: its wall seconds and the process's involuntary context switches in it.
  void iteration_done(double seconds, long preemptions);

 private:
  enum class Phase { kWatch, kTryOne, kHold, kTryAll };
  bool governed_;
  int all_, team_;
  Phase phase_ = Phase::kWatch;
  int held_ = 0;
  double all_seconds_ = 0.0, one_seconds_ = 0.0;  // the last iteration timed on each team
};

// Wall time and involuntary context switches (getrusage, the whole process) of one iteration.
class IterationClock {
 public:
  IterationClock() { restart(); }
  void restart();
  // Feeds the iteration since restart() to `governor` and restarts.
  void lap(TeamGovernor& governor);

 private:
  std::chrono::steady_clock::time_point start_;
  long preemptions_at_start_ = 0;
};

}  // namespace md
