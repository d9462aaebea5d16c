#include "job_runner.h"

#include <malloc.h>

#include <algorithm>

#include "log.h"

namespace mds {

namespace {

double seconds_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// Progress 0..1 over the stages: reading 0-2 %, iterations 2-95 %, saliency 95-97 %, writing 97-100 %.
double overall_progress(const md::Progress& p) {
  const std::string_view stage = p.stage;
  if (stage == "reading") return 0.0;
  if (stage == "saliency") return 0.97;
  if (stage == "writing") return 0.98;
  return 0.02 + 0.93 * (p.total > 0 ? double(p.iteration) / p.total : 1.0);
}

}  // namespace

// One job being run by this replica. `stop` is the core's cancellation flag; the others say why.
struct JobRunner::Active {
  std::atomic<bool> stop{false};
  std::atomic<bool> lost{false};         // no longer this worker's: record nothing
  std::atomic<bool> interrupted{false};  // shutdown: give the job back to the queue
};

JobRunner::JobRunner(RunnerOptions options, JobStore& store, JobEvents& events, Metrics& metrics)
    : options_(std::move(options)), store_(store), events_(events), metrics_(metrics) {}

JobRunner::~JobRunner() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
    for (auto& [id, active] : active_) {
      active->interrupted = true;
      active->stop = true;
    }
  }
  stop_cv_.notify_all();
  events_.wake_all();
  for (std::thread& t : workers_) t.join();
  if (heartbeat_.joinable()) heartbeat_.join();
}

void JobRunner::start() {
  for (int i = 0; i < std::max(1, options_.workers); ++i) workers_.emplace_back([this] { worker_loop(); });
  heartbeat_ = std::thread([this] { heartbeat_loop(); });
}

std::size_t JobRunner::running() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return active_.size();
}

void JobRunner::drain(std::chrono::seconds grace) {
  draining_ = true;  // workers take no more jobs
  const auto deadline = std::chrono::steady_clock::now() + grace;
  while (running() > 0 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto& [id, active] : active_) {
      active->interrupted = true;
      active->stop = true;
    }
  }
  // The stopped jobs go back to the queue within an iteration; wait for that, briefly.
  const auto released = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (running() > 0 && std::chrono::steady_clock::now() < released)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  events_.wake_all();
}

void JobRunner::worker_loop() {
  const std::unique_ptr<JobSubscription> queued = events_.subscribe(kQueueTopic);
  auto last_warning = std::chrono::steady_clock::now() - std::chrono::minutes(1);
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      if (draining_) stop_cv_.wait(lock, [&] { return stopping_; });
      if (stopping_) return;
    }
    auto claimed = store_.claim(options_.owner);
    if (!claimed.ok()) {  // the store is unreachable: try again, and say so at most once a minute
      if (std::chrono::steady_clock::now() - last_warning > std::chrono::minutes(1)) {
        log_warn("cannot take a job: " + claimed.status().message());
        last_warning = std::chrono::steady_clock::now();
      }
      std::unique_lock<std::mutex> lock(mutex_);
      stop_cv_.wait_for(lock, options_.idle_poll, [&] { return stopping_; });
      continue;
    }
    if (!claimed.value()) {
      queued->wait(options_.idle_poll);
      continue;
    }
    run(std::move(*claimed.value()));
    // A job's working set (hundreds of MB for a scan) is freed now; give the pages back to
    // the system rather than keep the peak resident until the next large job.
    malloc_trim(0);
  }
}

void JobRunner::heartbeat_loop() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stop_cv_.wait_for(lock, options_.heartbeat, [&] { return stopping_; })) {
    std::vector<std::string> ids;
    for (const auto& [id, active] : active_) ids.push_back(id);
    lock.unlock();
    auto beat = store_.heartbeat(options_.owner, ids);
    lock.lock();
    if (!beat.ok()) continue;  // the store is unreachable: the jobs go on, their leases may run out
    for (const std::string& id : beat.value().cancel)
      if (auto it = active_.find(id); it != active_.end()) it->second->stop = true;
    for (const std::string& id : beat.value().lost)
      if (auto it = active_.find(id); it != active_.end()) {
        it->second->lost = true;
        it->second->stop = true;
      }
  }
}

void JobRunner::run(JobRecord job) {
  auto active = std::make_shared<Active>();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    active_[job.id] = active;
    if (stopping_) active->interrupted = active->stop = true;
  }
  md::Status outcome;
  std::string result;
  try {
    outcome = execute(job, *active, result);
  } catch (const std::bad_alloc&) {
    outcome = md::ResourceExhausted("the job ran out of memory; try a smaller mesh");
  } catch (const std::exception& e) {
    outcome = md::Status(md::StatusCode::kInternal, std::string("internal error: ") + e.what());
  } catch (...) {
    outcome = md::Status(md::StatusCode::kInternal, "internal error");
  }
  if (active->lost) {
    log_warn("job " + job.id + " is no longer this replica's (its lease ran out or it was deleted)");
  } else if (!outcome.ok() && (active->interrupted || outcome.code() == md::StatusCode::kUnavailable)) {
    // Shut down, or its input could not be read from the store (a database restarting): the job
    // is not at fault; it goes back to the queue (or, if even that fails, its lease runs out).
    if (md::Status released = store_.release(job); !released.ok())
      log_warn("job " + job.id + " could not be given back to the queue: " + released.message());
  } else {
    record(job, outcome, outcome.ok() ? &result : nullptr);
  }
  std::unique_lock<std::mutex> lock(mutex_);
  active_.erase(job.id);
  // The store is struggling: let it be a moment before the next claim.
  if (outcome.code() == md::StatusCode::kUnavailable && !active->interrupted)
    stop_cv_.wait_for(lock, options_.idle_poll, [&] { return stopping_ || draining_.load(); });
}

md::Status JobRunner::execute(JobRecord& job, Active& active, std::string& result) {
  const Clock::time_point started = job.started.value_or(Clock::now());
  MD_ASSIGN_OR_RETURN(std::string input, store_.read_input(job.id));
  md::RunControl control;
  control.threads = options_.threads_per_job;
  control.cancel = &active.stop;
  auto written = std::chrono::steady_clock::now() - std::chrono::hours(1);
  control.on_progress = [&](const md::Progress& p) {
    job.progress = std::max(job.progress, overall_progress(p));
    const bool new_stage = job.stage != p.stage;
    job.stage = p.stage;
    if (std::string_view(p.stage) == "denoise") {
      job.iteration = p.iteration;
      job.total_iterations = p.total;
    }
    // Every stage is written; iterations at most once per progress_interval. A DELETE on any
    // replica is learnt here (or by the heartbeat, whichever comes first).
    const auto now = std::chrono::steady_clock::now();
    if (!new_stage && now - written < options_.progress_interval) return;
    written = now;
    const auto cancel = store_.update(job);
    if (cancel.ok() && cancel.value()) active.stop = true;
    if (!cancel.ok() && cancel.status().code() == md::StatusCode::kNotFound) active.lost = active.stop = true;
  };
  md::ProcessOptions process;
  process.input_format = job.input_format;
  process.limits = options_.limits;
  if (job.params.max_vertices > 0 && job.params.max_vertices < process.limits.max_vertices)
    process.limits.limit_vertices(job.params.max_vertices);
  process.method = job.params.method;
  process.write.format = job.params.output;
  process.write.draco = job.params.draco;
  auto processed = options_.process(std::move(input), process, control);
  if (!processed.ok()) return processed.status();
  result = std::move(processed.value().bytes);
  const md::DocumentSummary& summary = processed.value().summary;
  const Clock::time_point done = Clock::now();
  job.statistics =
      statistics_to_json(summary, seconds_between(job.created, started), seconds_between(started, done));
  metrics_.vertices_processed += summary.vertices;
  metrics_.job_seconds.observe(seconds_between(started, done));
  log_info("job " + job.id + " succeeded: " + std::to_string(summary.vertices) + " vertices, " +
           std::to_string(summary.faces) + " faces, " + std::to_string(seconds_between(started, done)) +
           " s");
  return md::Status::Ok();
}

// Ok: succeeded; kCancelled: cancelled (DELETE); any other status: failed with its problem.
void JobRunner::record(const JobRecord& job, const md::Status& outcome, const std::string* result) {
  JobRecord done = job;
  done.state = outcome.ok()                                   ? JobState::kSucceeded
               : outcome.code() == md::StatusCode::kCancelled ? JobState::kCancelled
                                                              : JobState::kFailed;
  if (done.state == JobState::kFailed) done.error = problem_from_status(outcome);
  auto wait = std::chrono::milliseconds(250);
  for (;;) {
    const md::Status stored = store_.finish(done, result);
    if (stored.ok()) break;
    if (stored.code() == md::StatusCode::kNotFound) {
      log_warn("job " + job.id + " ended, but is no longer this replica's: " + stored.message());
      return;
    }
    // The store cannot be reached (a database restarting): the outcome is kept and written
    // once it can be, unless the job's lease runs out meanwhile and another replica takes it.
    log_warn("job " + job.id + ": cannot record its outcome yet (" + stored.message() + "); retrying");
    std::unique_lock<std::mutex> lock(mutex_);
    if (stop_cv_.wait_for(lock, wait, [&] { return stopping_; })) return;
    wait = std::min(wait * 2, std::chrono::milliseconds(2000));
  }
  if (done.state == JobState::kSucceeded) ++metrics_.jobs_finished_succeeded;
  if (done.state == JobState::kFailed) ++metrics_.jobs_finished_failed;
  if (done.state == JobState::kCancelled) ++metrics_.jobs_finished_cancelled;
}

}  // namespace mds
