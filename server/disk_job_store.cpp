#include "disk_job_store.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "io/file_bytes.h"
#include "log.h"

namespace mds {

namespace fs = std::filesystem;

namespace {

// Writes `bytes` to `path` atomically: temporary file in the same folder, fsync, rename, fsync folder.
// A full disk is kResourceExhausted (507), any other failure kUnavailable (503).
md::Status write_atomic(const fs::path& path, std::string_view bytes) {
  const fs::path tmp = path.string() + ".tmp";
  auto fail = [&](const char* what) {
    const bool no_space = errno == ENOSPC || errno == EDQUOT;
    std::string message = std::string(what) + " " + path.filename().string() + ": " + std::strerror(errno);
    ::unlink(tmp.c_str());
    return no_space ? md::ResourceExhausted(std::move(message)) : md::Unavailable(std::move(message));
  };
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0640);
  if (fd < 0) return fail("cannot create");
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      ::close(fd);
      return fail("cannot write");
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) {
    ::close(fd);
    return fail("cannot sync");
  }
  ::close(fd);
  if (::rename(tmp.c_str(), path.c_str()) != 0) return fail("cannot rename");
  const int dir = ::open(path.parent_path().c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir >= 0) {
    ::fsync(dir);
    ::close(dir);
  }
  return md::Status::Ok();
}

class FileSource final : public ByteSource {
 public:
  FileSource(int fd, std::size_t size) : fd_(fd), size_(size) {}
  ~FileSource() override { ::close(fd_); }
  std::size_t size() const override { return size_; }
  bool read(std::size_t offset, std::size_t n, std::string& out) const override {
    const std::size_t start = out.size();
    out.resize(start + n);
    std::size_t done = 0;
    while (done < n) {
      const ssize_t got =
          ::pread(fd_, out.data() + start + done, n - done, static_cast<off_t>(offset + done));
      if (got < 0 && errno == EINTR) continue;
      if (got <= 0) break;
      done += static_cast<std::size_t>(got);
    }
    out.resize(start + done);
    return done == n;
  }

 private:
  int fd_;
  std::size_t size_;
};

md::Status no_such_job(const std::string& id) { return md::NotFound("no job " + id.substr(0, 64)); }

}  // namespace

DiskJobStore::DiskJobStore(DiskStoreOptions options, JobEvents& events)
    : options_(std::move(options)), events_(events) {}

fs::path DiskJobStore::job_dir(const std::string& id) const { return options_.data_dir / "jobs" / id; }

fs::path DiskJobStore::input_path(const JobRecord& job) const {
  return job_dir(job.id) / (std::string("input.") + md::format_name(job.input_format));
}

fs::path DiskJobStore::result_path(const JobRecord& job) const {
  return job_dir(job.id) / (std::string("result.") + md::format_name(job.params.output));
}

std::shared_ptr<DiskJobStore::Entry> DiskJobStore::entry(const std::string& id) const {
  auto it = jobs_.find(id);
  return it == jobs_.end() ? nullptr : it->second;
}

std::shared_ptr<DiskJobStore::Entry> DiskJobStore::owned(const JobRecord& job) const {
  std::shared_ptr<Entry> e = entry(job.id);
  if (!e || e->record.state != JobState::kRunning || e->record.owner != job.owner ||
      e->record.attempts != job.attempts)
    return nullptr;
  return e;
}

void DiskJobStore::enqueue(const JobRecord& job) {
  auto later = std::find_if(queue_.begin(), queue_.end(), [&](const std::string& id) {
    return jobs_.at(id)->record.created > job.created;
  });
  queue_.insert(later, job.id);
}

md::Status DiskJobStore::write_record(const JobRecord& record) const {
  return write_atomic(job_dir(record.id) / "job.json", to_wire(record_to_json(record)));
}

md::Status DiskJobStore::save(Entry& e) {
  std::lock_guard<std::mutex> io(e.io);
  if (e.deleted) return md::Status::Ok();
  JobRecord record;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    record = e.record;
  }
  return write_record(record);
}

// While the process runs, memory holds the truth and the record on disk trails it: a record that
// cannot be written now (a full disk) is written by the job's next change. For a claim or a
// release, what a restart would read instead is safe: a job still queued or running on disk is
// run (again).
void DiskJobStore::save_or_warn(Entry& e) {
  if (md::Status saved = save(e); !saved.ok()) log_warn("job " + e.record.id + ": " + saved.message());
}

// An outcome or a cancel request is on disk before a GET can read it, so a kill -9 right after a
// client saw "succeeded" cannot turn the job back into a queued one (and delete its result). A
// record that cannot be written still changes in memory, as in save_or_warn().
void DiskJobStore::write_then_apply(Entry& e, const std::function<void(JobRecord&)>& change) {
  JobRecord next;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    next = e.record;
  }
  change(next);
  if (!e.deleted)
    if (md::Status saved = write_record(next); !saved.ok())
      log_warn("job " + next.id + ": " + saved.message());
  std::lock_guard<std::mutex> lock(mutex_);
  change(e.record);
}

void DiskJobStore::recover(JobRecord& job) {
  job.owner.clear();
  if (job.cancel_requested) {
    job.state = JobState::kCancelled;
    job.finished = Clock::now();
  } else if (job.attempts < options_.max_attempts) {
    job.state = JobState::kQueued;  // run again from its stored input
    job.progress = 0;
    job.iteration = 0;
    job.started.reset();
  } else {
    job.state = JobState::kFailed;
    job.finished = Clock::now();
    job.error = make_problem(500, "interrupted: the server stopped while this job was running, " +
                                      std::to_string(job.attempts) + " times; submit it again");
  }
  job.stage = state_name(job.state);
  ++job.version;
}

md::StatusOr<std::size_t> DiskJobStore::open() {
  std::error_code ec;
  fs::create_directories(options_.data_dir / "jobs", ec);
  if (ec)
    return md::Status(md::StatusCode::kInternal,
                      "cannot create " + (options_.data_dir / "jobs").string() + ": " + ec.message());
  std::vector<std::shared_ptr<Entry>> loaded;
  for (const auto& dir : fs::directory_iterator(options_.data_dir / "jobs", ec)) {
    if (!dir.is_directory()) continue;
    std::string text;
    std::optional<JobRecord> record;
    if (md::read_file_bytes((dir.path() / "job.json").string(), text)) {
      const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
      record = record_from_json(j);
    }
    if (!record || record->id != dir.path().filename().string()) {
      fs::remove_all(dir.path(), ec);  // an upload that never got its record: nothing to serve
      continue;
    }
    for (const auto& f : fs::directory_iterator(dir.path(), ec))
      if (f.path().extension() == ".tmp") fs::remove(f.path(), ec);  // half-written, never renamed
    auto e = std::make_shared<Entry>();
    e->record = std::move(*record);
    const bool was_running = e->record.state == JobState::kRunning;
    if (was_running) recover(e->record);
    if (e->record.state != JobState::kSucceeded) fs::remove(result_path(e->record), ec);
    loaded.push_back(e);
    if (was_running) MD_RETURN_IF_ERROR(save(*e));
  }
  std::lock_guard<std::mutex> lock(mutex_);
  for (const auto& e : loaded) {
    jobs_[e->record.id] = e;
    if (!e->record.idempotency_key.empty()) keys_[e->record.idempotency_key] = e->record.id;
  }
  for (const auto& e : loaded)
    if (e->record.state == JobState::kQueued) enqueue(e->record);
  return queue_.size();
}

md::StatusOr<JobStore::Created> DiskJobStore::create(const NewJob& request) {
  const auto queue_full = md::Unavailable("the job queue is full; retry later");
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (auto key = keys_.find(request.idempotency_key); key != keys_.end())
      return Created{jobs_.at(key->second)->record, true};
    if (queue_.size() >= request.queue_capacity) return queue_full;
  }
  auto e = std::make_shared<Entry>();
  e->record =
      new_job_record(request.params, request.input_format, request.input.size(), request.idempotency_key);
  const JobRecord& job = e->record;
  const fs::path dir = job_dir(job.id);
  std::error_code ec;
  if (!fs::create_directories(dir, ec) || ec) {
    const std::string message = "cannot store the upload: cannot create the job folder: " + ec.message();
    if (ec == std::errc::no_space_on_device) return md::ResourceExhausted(message);
    return md::Unavailable(message);
  }
  md::Status stored = write_atomic(input_path(job), request.input);
  if (stored.ok()) stored = write_record(job);
  if (!stored.ok()) {
    fs::remove_all(dir, ec);
    return md::Status(stored.code(), "cannot store the upload: " + stored.message());
  }
  {
    std::unique_lock<std::mutex> lock(mutex_);
    std::optional<JobRecord> first;
    if (auto key = keys_.find(request.idempotency_key); key != keys_.end())
      first = jobs_.at(key->second)->record;  // a request with the same key won the race meanwhile
    if (first || queue_.size() >= request.queue_capacity) {
      lock.unlock();
      fs::remove_all(dir, ec);
      if (first) return Created{*first, true};
      return queue_full;
    }
    if (!request.idempotency_key.empty()) keys_[request.idempotency_key] = job.id;
    jobs_[job.id] = e;
    enqueue(job);
  }
  events_.publish(kQueueTopic);
  MD_ASSIGN_OR_RETURN(JobRecord queued, get(job.id));
  return Created{std::move(queued), false};
}

md::StatusOr<JobRecord> DiskJobStore::get(const std::string& id) {
  std::lock_guard<std::mutex> lock(mutex_);
  std::shared_ptr<Entry> e = is_valid_job_id(id) ? entry(id) : nullptr;
  if (!e) return no_such_job(id);
  JobRecord record = e->record;
  if (record.state == JobState::kQueued) {
    auto place = std::find(queue_.begin(), queue_.end(), id);
    record.queue_position = static_cast<int>(place - queue_.begin());
  }
  return record;
}

md::StatusOr<JobPage> DiskJobStore::list(std::size_t limit, const std::optional<JobCursor>& after) {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<std::pair<JobCursor, const Entry*>> listed;
  for (const auto& [id, e] : jobs_) {
    JobCursor at = cursor_of(e->record);
    if (!after || listed_after(at, *after)) listed.emplace_back(std::move(at), e.get());
  }
  const std::size_t shown = std::min(limit, listed.size());
  const auto newer = [](const auto& a, const auto& b) { return listed_after(b.first, a.first); };
  std::partial_sort(listed.begin(), listed.begin() + static_cast<std::ptrdiff_t>(shown), listed.end(), newer);
  JobPage page;
  for (std::size_t i = 0; i < shown; ++i) {
    JobRecord record = listed[i].second->record;
    if (record.state == JobState::kQueued)
      record.queue_position =
          static_cast<int>(std::find(queue_.begin(), queue_.end(), record.id) - queue_.begin());
    page.jobs.push_back(std::move(record));
  }
  if (shown < listed.size() && shown > 0) page.next = listed[shown - 1].first;
  return page;
}

md::StatusOr<std::optional<JobRecord>> DiskJobStore::find_by_key(const std::string& idempotency_key) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto key = keys_.find(idempotency_key);
  if (key == keys_.end()) return std::optional<JobRecord>();
  return std::optional<JobRecord>(jobs_.at(key->second)->record);
}

md::StatusOr<std::string> DiskJobStore::read_input(const std::string& id) {
  MD_ASSIGN_OR_RETURN(const JobRecord job, get(id));
  std::string bytes;
  if (!md::read_file_bytes(input_path(job).string(), bytes))
    return md::Status(md::StatusCode::kInternal, "the job's input file is missing");
  return bytes;
}

md::StatusOr<std::shared_ptr<const ByteSource>> DiskJobStore::open_result(const std::string& id) {
  MD_ASSIGN_OR_RETURN(const JobRecord job, get(id));
  const md::Status none = md::NotFound("the result has expired or was deleted");
  if (job.state != JobState::kSucceeded) return none;
  const int fd = ::open(result_path(job).c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return none;
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    ::close(fd);
    return none;
  }
  return std::shared_ptr<const ByteSource>(
      std::make_shared<FileSource>(fd, static_cast<std::size_t>(st.st_size)));
}

md::StatusOr<JobRecord> DiskJobStore::cancel(const std::string& id) {
  std::shared_ptr<Entry> e;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    e = is_valid_job_id(id) ? entry(id) : nullptr;
    if (!e) return no_such_job(id);
  }
  {
    // Under io, finish() cannot end the job in between, and claim() cannot take it once it is out
    // of the queue. A release() in between leaves a queued job asked to stop: its next run stops
    // at its first progress write and ends cancelled.
    std::lock_guard<std::mutex> io(e->io);
    JobState state;
    bool asked;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      state = e->record.state;
      asked = e->record.cancel_requested;
      if (state == JobState::kQueued) std::erase(queue_, id);
    }
    if (state == JobState::kQueued)
      write_then_apply(*e, [finished = Clock::now()](JobRecord& job) {
        job.state = JobState::kCancelled;
        job.stage = state_name(job.state);
        job.finished = finished;
        ++job.version;
      });
    else if (state == JobState::kRunning && !asked)
      write_then_apply(*e, [](JobRecord& job) {
        job.cancel_requested = true;
        ++job.version;
      });
  }
  events_.publish(id);
  return get(id);
}

md::Status DiskJobStore::remove(const std::string& id) {
  std::shared_ptr<Entry> e;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    e = entry(id);
    if (!e) return no_such_job(id);
    jobs_.erase(id);
    std::erase(queue_, id);
    if (auto key = keys_.find(e->record.idempotency_key); key != keys_.end() && key->second == id)
      keys_.erase(key);
  }
  {
    std::lock_guard<std::mutex> io(e->io);
    e->deleted = true;
    std::error_code ec;
    fs::remove_all(job_dir(id), ec);
  }
  events_.publish(id);
  return md::Status::Ok();
}

md::StatusOr<std::size_t> DiskJobStore::expire() {
  const Clock::time_point now = Clock::now();
  std::vector<std::string> old;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& [id, e] : jobs_)
      if (is_terminal(e->record.state) && e->record.finished &&
          now - *e->record.finished > options_.retention)
        old.push_back(id);
  }
  for (const std::string& id : old) remove(id);
  return old.size();
}

md::StatusOr<std::map<JobState, std::size_t>> DiskJobStore::count_by_state() {
  std::map<JobState, std::size_t> counts;
  std::lock_guard<std::mutex> lock(mutex_);
  for (const auto& [id, e] : jobs_) ++counts[e->record.state];
  return counts;
}

md::Status DiskJobStore::ready() {
  std::lock_guard<std::mutex> lock(probe_mutex_);
  const auto now = std::chrono::steady_clock::now();
  if (now - probed_at_ >= std::chrono::seconds(1)) {
    probed_at_ = now;
    const fs::path probe = options_.data_dir / ".ready-probe";
    probe_ok_ = write_atomic(probe, std::string(4096, '\0')).ok();  // a page, as a record or an upload needs
    ::unlink(probe.c_str());
  }
  return probe_ok_ ? md::Status::Ok() : md::Unavailable("the data folder cannot be written");
}

md::StatusOr<std::optional<JobRecord>> DiskJobStore::claim(const std::string& owner) {
  std::shared_ptr<Entry> e;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (queue_.empty()) return std::optional<JobRecord>();
    e = jobs_.at(queue_.front());
    queue_.pop_front();
    JobRecord& job = e->record;
    job.state = JobState::kRunning;
    job.stage = "reading";
    job.owner = owner;
    job.started = Clock::now();
    ++job.attempts;
    ++job.version;
  }
  save_or_warn(*e);
  events_.publish(e->record.id);
  std::lock_guard<std::mutex> lock(mutex_);
  return std::optional<JobRecord>(e->record);
}

md::StatusOr<bool> DiskJobStore::update(const JobRecord& job) {
  bool cancel = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    std::shared_ptr<Entry> e = owned(job);
    if (!e) return no_such_job(job.id);
    JobRecord& stored = e->record;
    stored.progress = std::max(stored.progress, job.progress);
    stored.stage = job.stage;
    stored.iteration = job.iteration;
    stored.total_iterations = job.total_iterations;
    ++stored.version;
    cancel = stored.cancel_requested;
  }
  events_.publish(job.id);  // progress lives in memory only: a restart runs the job again anyway
  return cancel;
}

md::StatusOr<Heartbeat> DiskJobStore::heartbeat(const std::string& owner,
                                                const std::vector<std::string>& running) {
  Heartbeat beat;
  std::lock_guard<std::mutex> lock(mutex_);
  for (const std::string& id : running) {
    std::shared_ptr<Entry> e = entry(id);
    if (!e || e->record.state != JobState::kRunning || e->record.owner != owner)
      beat.lost.push_back(id);
    else if (e->record.cancel_requested)
      beat.cancel.push_back(id);
  }
  return beat;
}

md::Status DiskJobStore::finish(const JobRecord& job, const std::string* result) {
  std::shared_ptr<Entry> e;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    e = owned(job);
    if (!e) return no_such_job(job.id);
  }
  std::lock_guard<std::mutex> io(e->io);
  if (e->deleted) return no_such_job(job.id);
  JobRecord done = job;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (e->record
            .cancel_requested) {  // asked (202): it ends cancelled, even when its run got to the end first
      done.state = JobState::kCancelled;
      done.error.reset();
      result = nullptr;
    }
  }
  // A disk that cannot take the result will not take it on a retry either: the job fails.
  if (result)
    if (md::Status stored = write_atomic(result_path(job), *result); !stored.ok()) {
      done.state = JobState::kFailed;
      done.error =
          problem_from_status(md::Status(stored.code(), "cannot store the result: " + stored.message()));
      result = nullptr;
    }
  write_then_apply(*e, [&done, result, finished = Clock::now()](JobRecord& stored) {
    stored.state = done.state;
    stored.stage = state_name(done.state);
    stored.error = done.error;
    stored.statistics = done.statistics;
    stored.finished = finished;
    stored.owner.clear();
    stored.cancel_requested = false;
    if (result) {
      stored.result_bytes = result->size();
      stored.progress = 1.0;
    }
    ++stored.version;
  });
  events_.publish(job.id);
  return md::Status::Ok();
}

md::Status DiskJobStore::release(const JobRecord& job) {
  std::shared_ptr<Entry> e;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    e = owned(job);
    if (!e) return no_such_job(job.id);
    JobRecord& stored = e->record;
    stored.state = JobState::kQueued;
    stored.stage = state_name(stored.state);
    stored.owner.clear();
    stored.progress = 0;
    stored.iteration = 0;
    stored.started.reset();
    --stored.attempts;
    ++stored.version;
    enqueue(stored);
  }
  save_or_warn(*e);
  events_.publish(job.id);
  events_.publish(kQueueTopic);
  return md::Status::Ok();
}

}  // namespace mds
