#include "util/team_governor.h"

#include <sys/resource.h>

namespace md {

TeamGovernor::TeamGovernor(int requested, int cores)
    : governed_(requested == 0 && cores > 1), all_(requested == 0 ? cores : requested), team_(all_) {}

void TeamGovernor::iteration_done(double seconds, long preemptions) {
  if (!governed_) return;
  switch (phase_) {
    case Phase::kWatch:
      if (preemptions >= kMinPreemptions && preemptions >= kPreemptionsPerSecond * seconds) {
        all_seconds_ = seconds;
        phase_ = Phase::kTryOne;
        team_ = 1;
      }
      return;
    case Phase::kTryOne:
      one_seconds_ = seconds;
      team_ = one_seconds_ <= kOneThreadShare * all_seconds_ ? 1 : all_;
      phase_ = Phase::kHold;
      held_ = 0;
      return;
    case Phase::kHold:
      if (team_ == 1) one_seconds_ = seconds;
      if (++held_ < kHoldIterations) return;
      // On one thread: time all cores again. On all: watch again (a contended iteration there
      // tries one thread anew).
      phase_ = team_ == 1 ? Phase::kTryAll : Phase::kWatch;
      team_ = all_;
      return;
    case Phase::kTryAll:
      all_seconds_ = seconds;
      if (one_seconds_ > kOneThreadShare * all_seconds_) {
        phase_ = Phase::kWatch;
      } else {
        team_ = 1;
        phase_ = Phase::kHold;
        held_ = 0;
      }
      return;
  }
}

namespace {
long involuntary_switches() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_nivcsw;
}
}  // namespace

void IterationClock::restart() {
  start_ = std::chrono::steady_clock::now();
  preemptions_at_start_ = involuntary_switches();
}

void IterationClock::lap(TeamGovernor& governor) {
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  governor.iteration_done(seconds, involuntary_switches() - preemptions_at_start_);
  restart();
}

}  // namespace md
