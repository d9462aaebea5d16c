#include "job_queue.h"

#include "log.h"

#include <malloc.h>

#include <algorithm>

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

JobQueue::JobQueue(QueueOptions options, JobStore& store, JobEvents& events, Metrics& metrics)
    : options_(std::move(options)), store_(store), events_(events), metrics_(metrics) {}

JobQueue::~JobQueue() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
    for (auto& job : active_) job->cancel = true;
  }
  work_ready_.notify_all();
  events_.wake_all();
  for (std::thread& t : workers_) t.join();
}

void JobQueue::start() {
  for (int i = 0; i < std::max(1, options_.workers); ++i) workers_.emplace_back([this] { worker_loop(); });
}

bool JobQueue::submit(const std::shared_ptr<Job>& job) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (draining_ || queue_.size() >= options_.capacity) return false;
    queue_.push_back(job);
  }
  work_ready_.notify_one();
  events_.publish(*job);
  return true;
}

void JobQueue::cancel(const std::shared_ptr<Job>& job) {
  job->cancel = true;
  bool was_queued = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = std::find(queue_.begin(), queue_.end(), job);
    if (it != queue_.end()) {
      queue_.erase(it);
      was_queued = true;
    }
  }
  if (was_queued) finish(*job, md::Status(md::StatusCode::kCancelled, "cancelled"));
}

int JobQueue::position(const Job& job) const {
  std::lock_guard<std::mutex> lock(mutex_);
  for (std::size_t i = 0; i < queue_.size(); ++i)
    if (queue_[i].get() == &job) return static_cast<int>(i);
  return -1;
}

std::size_t JobQueue::depth() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return queue_.size();
}

std::size_t JobQueue::running() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return active_.size();
}

bool JobQueue::full() const { return depth() >= options_.capacity; }

void JobQueue::drain(std::chrono::seconds grace) {
  draining_ = true;
  const auto deadline = std::chrono::steady_clock::now() + grace;
  while (running() > 0 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;  // workers take no more queued jobs
    for (auto& job : active_) job->cancel = true;
  }
  work_ready_.notify_all();
  events_.wake_all();
}

void JobQueue::worker_loop() {
  for (;;) {
    std::shared_ptr<Job> job;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      // Draining: queued jobs stay queued on disk for the next start instead of being begun
      // and then cut off at the end of the grace period.
      work_ready_.wait(lock, [&] { return stopping_ || (!queue_.empty() && !draining_); });
      if (stopping_) return;
      job = queue_.front();
      queue_.pop_front();
      active_.push_back(job);
    }
    try {
      run(job);
    } catch (const std::bad_alloc&) {
      finish(*job, md::ResourceExhausted("the job ran out of memory; try a smaller mesh"));
    } catch (const std::exception& e) {
      finish(*job, md::Status(md::StatusCode::kInternal, std::string("internal error: ") + e.what()));
    } catch (...) {
      finish(*job, md::Status(md::StatusCode::kInternal, "internal error"));
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      std::erase(active_, job);
    }
    // A job's working set (hundreds of MB for a scan) is freed now; give the pages back to
    // the system rather than keep the peak resident until the next large job.
    malloc_trim(0);
  }
}

// Ok: succeeded; kCancelled: cancelled (or interrupted, when the server is draining); any other
// status: failed with its problem.
void JobQueue::finish(Job& job, const md::Status& outcome) {
  const bool cancelled = outcome.code() == md::StatusCode::kCancelled;
  const bool interrupted = cancelled && draining_;
  {
    std::lock_guard<std::mutex> lock(job.mutex);
    job.state = outcome.ok()                ? JobState::kSucceeded
                : cancelled && !interrupted ? JobState::kCancelled
                                            : JobState::kFailed;
    job.stage = state_name(job.state);
    job.finished = Clock::now();
    if (interrupted)
      job.error =
          make_problem(500, "interrupted: the server shut down while this job was running; submit it again");
    else if (job.state == JobState::kFailed)
      job.error = problem_from_status(outcome);
    if (job.state == JobState::kSucceeded) job.progress = 1.0;
    ++job.version;
  }
  store_.save(job);
  if (job.state == JobState::kSucceeded) ++metrics_.jobs_finished_succeeded;
  if (job.state == JobState::kFailed) ++metrics_.jobs_finished_failed;
  if (job.state == JobState::kCancelled) ++metrics_.jobs_finished_cancelled;
  events_.publish(job);
}

void JobQueue::run(const std::shared_ptr<Job>& job) {
  const Clock::time_point started = Clock::now();
  if (job->cancel)
    return finish(*job, md::Status(md::StatusCode::kCancelled, "cancelled"));  // cancelled as it was taken
  {
    std::lock_guard<std::mutex> lock(job->mutex);
    job->state = JobState::kRunning;
    job->stage = "reading";
    job->started = started;
    ++job->version;
  }
  store_.save(*job);
  events_.publish(*job);
  auto input = store_.read_input(*job);
  if (!input.ok()) return finish(*job, input.status());
  md::RunControl control;
  control.threads = options_.threads_per_job;
  control.cancel = &job->cancel;
  control.on_progress = [&](const md::Progress& p) {
    {
      std::lock_guard<std::mutex> lock(job->mutex);
      job->progress = std::max(job->progress, overall_progress(p));
      job->stage = p.stage;
      if (std::string(p.stage) == "denoise") {
        job->iteration = p.iteration;
        job->total_iterations = p.total;
      }
      ++job->version;
    }
    events_.publish(*job);
  };
  md::ProcessOptions process;
  process.input_format = job->input_format;
  process.limits = options_.limits;
  if (job->params.max_vertices > 0 && job->params.max_vertices < process.limits.max_vertices)
    process.limits.limit_vertices(job->params.max_vertices);
  process.method = job->params.method;
  process.write.format = job->params.output;
  process.write.draco = job->params.draco;
  auto result = options_.process(std::move(input).value(), process, control);
  if (!result.ok()) return finish(*job, result.status());
  const std::string& bytes = result.value().bytes;
  if (md::Status stored = store_.save_result(*job, bytes); !stored.ok())
    return finish(*job, md::Status(stored.code(), "cannot store the result: " + stored.message()));
  const Clock::time_point done = Clock::now();
  {
    std::lock_guard<std::mutex> lock(job->mutex);
    job->statistics = statistics_to_json(result.value().summary, seconds_between(job->created, started),
                                         seconds_between(started, done));
  }
  metrics_.vertices_processed += result.value().summary.vertices;
  metrics_.job_seconds.observe(seconds_between(started, done));
  log_info("job " + job->id + " succeeded: " + std::to_string(result.value().summary.vertices) +
           " vertices, " + std::to_string(result.value().summary.faces) + " faces, " +
           std::to_string(seconds_between(started, done)) + " s");
  finish(*job, md::Status::Ok());
}

}  // namespace mds
