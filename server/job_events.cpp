#include "job_events.h"

namespace mds {

namespace {

uint64_t version_now(const Job& job) {
  std::lock_guard<std::mutex> lock(job.mutex);
  return job.version;
}

}  // namespace

void LocalJobEvents::publish(const Job&) {
  { std::lock_guard<std::mutex> lock(mutex_); }  // orders the change before a waiter's check
  changed_.notify_all();
}

void LocalJobEvents::wake_all() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++wake_generation_;
  }
  changed_.notify_all();
}

uint64_t LocalJobEvents::wait(const Job& job, uint64_t seen, std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(mutex_);
  const uint64_t generation = wake_generation_;
  changed_.wait_for(lock, timeout,
                    [&] { return version_now(job) != seen || wake_generation_ != generation; });
  return version_now(job);
}

}  // namespace mds
