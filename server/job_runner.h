// The workers: a fixed pool of threads that claim queued jobs from the store, run the pipeline
// the CLI runs (md::process) on them, and record the outcome; plus one heartbeat thread that
// renews their leases and learns of cancellations. HTTP connection threads never run a job.
// Knows nothing of HTTP: an outcome is a core Status, mapped to a status code by the API.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "io/read_limits.h"
#include "job_events.h"
#include "job_store.h"
#include "metrics.h"
#include "pipeline/process.h"

namespace mds {

// What a worker runs on a job's input: the pipeline the CLI runs too. A parameter so that the
// runner's handling of a core that fails, throws or runs out of memory can be tested with one
// that does so.
using ProcessFunction = std::function<md::StatusOr<md::ProcessResult>(std::string, const md::ProcessOptions&,
                                                                      const md::RunControl&)>;

struct RunnerOptions {
  int workers = 2;                           // jobs that run at once
  int threads_per_job = 1;                   // core threads per job (0 = all cores)
  md::ReadLimits limits;                     // for every input; a job's own max_vertices may lower it
  ProcessFunction process = md::process;     // a job it throws for fails alone (500, or 507 for bad_alloc)
  std::string owner = "local";               // this replica's id, recorded on the jobs it runs
  std::chrono::milliseconds heartbeat{250};  // lease renewal and cancellation checks
  std::chrono::milliseconds progress_interval{0};  // least time between two progress writes
  std::chrono::milliseconds idle_poll{1000};       // an idle worker looks at the queue this often
};

class JobRunner {
 public:
  JobRunner(RunnerOptions options, JobStore& store, JobEvents& events, Metrics& metrics);
  ~JobRunner();

  void start();
  std::size_t running() const;

  // SIGTERM: no new jobs; running jobs get `grace` to finish, then are stopped and given back
  // to the queue (another replica, or the next start, runs them again from their input).
  void drain(std::chrono::seconds grace);
  bool draining() const { return draining_; }

 private:
  struct Active;
  void worker_loop();
  void heartbeat_loop();
  void run(JobRecord job);
  md::Status execute(JobRecord& job, Active& active, std::string& result);
  // Records the outcome; a store that cannot be reached is tried again until it can or the
  // job is no longer this worker's (its lease ran out and another replica took it).
  void record(const JobRecord& job, const md::Status& outcome, const std::string* result);

  RunnerOptions options_;
  JobStore& store_;
  JobEvents& events_;
  Metrics& metrics_;
  mutable std::mutex mutex_;
  std::condition_variable stop_cv_;
  std::map<std::string, std::shared_ptr<Active>> active_;  // by job id
  std::vector<std::thread> workers_;
  std::thread heartbeat_;
  bool stopping_ = false;  // under mutex_
  std::atomic<bool> draining_{false};
};

}  // namespace mds
