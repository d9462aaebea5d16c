// The bounded FIFO queue and the fixed pool of worker threads that run the core. HTTP
// connection threads only enqueue and read; denoising happens here.
#pragma once

#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "io/read_limits.h"
#include "job.h"
#include "job_events.h"
#include "job_store.h"
#include "metrics.h"
#include "pipeline/process.h"

namespace mds {

// What a worker runs on a job's input: the pipeline the CLI runs too. A parameter so that the
// queue's handling of a core that fails, throws or runs out of memory can be tested with one
// that does so.
using ProcessFunction = std::function<md::StatusOr<md::ProcessResult>(std::string, const md::ProcessOptions&,
                                                                      const md::RunControl&)>;

struct QueueOptions {
  int workers = 2;                        // jobs that run at once
  int threads_per_job = 1;                // core threads per job (0 = all cores)
  std::size_t capacity = 64;              // queued jobs beyond which submissions get 503
  md::ReadLimits limits;                  // for every input; a job's own max_vertices may lower it
  ProcessFunction process = md::process;  // a job it throws for fails alone (500, or 507 for bad_alloc)
};

class JobQueue {
 public:
  JobQueue(QueueOptions options, JobStore& store, JobEvents& events, Metrics& metrics);
  ~JobQueue();

  void start();
  bool submit(const std::shared_ptr<Job>& job);  // false when the queue is full or draining
  void cancel(const std::shared_ptr<Job>& job);  // queued: cancelled at once; running: within one iteration
  int position(const Job& job) const;            // 0-based place in the queue, -1 if not queued
  std::size_t depth() const;
  std::size_t running() const;
  bool full() const;

  // SIGTERM: no new jobs; running jobs get `grace` to finish, then are cancelled and recorded
  // as interrupted. Queued jobs stay queued on disk for the next start.
  void drain(std::chrono::seconds grace);
  bool draining() const { return draining_; }

 private:
  void worker_loop();
  void run(const std::shared_ptr<Job>& job);
  void finish(Job& job, const md::Status& outcome);

  QueueOptions options_;
  JobStore& store_;
  JobEvents& events_;  // every change of a job is published here
  Metrics& metrics_;
  mutable std::mutex mutex_;
  mutable std::condition_variable work_ready_;
  std::deque<std::shared_ptr<Job>> queue_;
  std::vector<std::shared_ptr<Job>> active_;
  std::vector<std::thread> workers_;
  bool stopping_ = false;
  std::atomic<bool> draining_{false};
};

}  // namespace mds
