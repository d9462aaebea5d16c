// The event fan-out: a job's change is published, and readers (event streams, synchronous
// requests) wait for the next change of one job. An interface, passed in: in one process it is
// a condition variable (LocalJobEvents); across replicas it is what the shared store announces.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>

#include "job.h"

namespace mds {

class JobEvents {
 public:
  virtual ~JobEvents() = default;
  // `job` changed: its version was bumped.
  virtual void publish(const Job& job) = 0;
  // Every waiter returns now (shutdown).
  virtual void wake_all() = 0;
  // Waits until `job`'s version is other than `seen`, `timeout` passes or wake_all() is called;
  // returns its version then.
  virtual uint64_t wait(const Job& job, uint64_t seen, std::chrono::milliseconds timeout) = 0;
};

class LocalJobEvents final : public JobEvents {
 public:
  void publish(const Job& job) override;
  void wake_all() override;
  uint64_t wait(const Job& job, uint64_t seen, std::chrono::milliseconds timeout) override;

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  uint64_t wake_generation_ = 0;  // bumped by wake_all()
};

}  // namespace mds
