#include "job_store.h"

#include "io/file_bytes.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>

namespace mds {

namespace fs = std::filesystem;

namespace {

int64_t to_ms(Clock::time_point t) {
  return std::chrono::duration_cast<std::chrono::milliseconds>(t.time_since_epoch()).count();
}
Clock::time_point from_ms(int64_t ms) { return Clock::time_point(std::chrono::milliseconds(ms)); }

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

bool read_whole(const fs::path& path, std::string& out) { return md::read_file_bytes(path.string(), out); }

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

nlohmann::json record_of(const Job& job) {
  std::lock_guard<std::mutex> lock(job.mutex);
  nlohmann::json j = {{"id", job.id},
                      {"state", state_name(job.state)},
                      {"params",
                       [&] {
                         nlohmann::json p = job.params.to_json();
                         p["max_vertices"] = job.params.max_vertices;
                         return p;
                       }()},
                      {"input_format", md::format_name(job.input_format)},
                      {"input_bytes", job.input_bytes},
                      {"created_ms", to_ms(job.created)},
                      {"progress", job.progress},
                      {"stage", job.stage},
                      {"result_bytes", job.result_bytes},
                      {"statistics", job.statistics}};
  if (job.started) j["started_ms"] = to_ms(*job.started);
  if (job.finished) j["finished_ms"] = to_ms(*job.finished);
  if (job.error) j["error"] = job.error->to_json();
  if (!job.idempotency_key.empty()) j["idempotency_key"] = job.idempotency_key;
  return j;
}

}  // namespace

std::string random_job_id() {
  std::random_device device;  // the OS source (/dev/urandom), not a seeded PRNG
  std::string id;
  static const char* kHex = "0123456789abcdef";
  for (int word = 0; word < 4; ++word) {
    uint32_t bits = device();
    for (int k = 0; k < 8; ++k, bits >>= 4) id += kHex[bits & 0xF];
  }
  return id;
}

bool is_valid_job_id(const std::string& id) {
  return id.size() == 32 && std::all_of(id.begin(), id.end(), [](char c) {
           return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f');
         });
}

JobStore::JobStore(StoreOptions options) : options_(std::move(options)) {}

fs::path JobStore::job_dir(const std::string& id) const { return options_.data_dir / "jobs" / id; }

std::shared_ptr<Job> JobStore::load(const fs::path& dir) {
  std::string text;
  if (!is_valid_job_id(dir.filename().string()) || !read_whole(dir / "job.json", text)) return nullptr;
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || j.value("id", std::string()) != dir.filename().string()) return nullptr;
  const auto params = JobParams::from_json(j.value("params", nlohmann::json()));
  const auto state = state_from_name(j.value("state", std::string()));
  const auto input_format = md::format_from_name(j.value("input_format", std::string()));
  if (!params || !state || !input_format) return nullptr;
  auto job = std::make_shared<Job>();
  job->id = j["id"];
  job->params = *params;
  job->state = *state;
  job->input_format = *input_format;
  job->input_bytes = j.value("input_bytes", std::size_t{0});
  job->created = from_ms(j.value("created_ms", int64_t{0}));
  job->progress = j.value("progress", 0.0);
  job->stage = j.value("stage", std::string("queued"));
  job->result_bytes = j.value("result_bytes", std::size_t{0});
  job->statistics = j.value("statistics", nlohmann::json());
  if (j.contains("started_ms")) job->started = from_ms(j["started_ms"]);
  if (j.contains("finished_ms")) job->finished = from_ms(j["finished_ms"]);
  if (j.contains("error")) job->error = problem_from_json(j["error"]);
  job->idempotency_key = j.value("idempotency_key", std::string());
  return job;
}

md::StatusOr<std::vector<std::shared_ptr<Job>>> JobStore::open() {
  std::error_code ec;
  fs::create_directories(options_.data_dir / "jobs", ec);
  if (ec)
    return md::Status(md::StatusCode::kInternal,
                      "cannot create " + (options_.data_dir / "jobs").string() + ": " + ec.message());
  std::vector<std::shared_ptr<Job>> requeue;
  for (const auto& entry : fs::directory_iterator(options_.data_dir / "jobs", ec)) {
    if (!entry.is_directory()) continue;
    std::shared_ptr<Job> job = load(entry.path());
    if (!job) {
      fs::remove_all(entry.path(), ec);  // an upload that never got its record: nothing to serve
      continue;
    }
    for (const auto& f : fs::directory_iterator(entry.path(), ec))
      if (f.path().extension() == ".tmp") fs::remove(f.path(), ec);  // half-written, never renamed
    if (job->state == JobState::kRunning) {
      job->state = JobState::kFailed;
      job->stage = "failed";
      job->finished = Clock::now();
      job->error =
          make_problem(500, "interrupted: the server stopped while this job was running; submit it again");
      save(*job);
    }
    if (job->state != JobState::kSucceeded) fs::remove(result_path(*job), ec);
    if (job->state == JobState::kQueued) requeue.push_back(job);
    std::lock_guard<std::mutex> lock(mutex_);
    jobs_[job->id] = job;
    if (!job->idempotency_key.empty()) keys_[job->idempotency_key] = job->id;
  }
  std::sort(requeue.begin(), requeue.end(),
            [](const auto& a, const auto& b) { return a->created < b->created; });
  return requeue;
}

std::shared_ptr<Job> JobStore::find_by_key(const std::string& idempotency_key) const {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = keys_.find(idempotency_key);
  return it == keys_.end() ? nullptr : jobs_.at(it->second);
}

md::StatusOr<JobStore::Created> JobStore::create(const JobParams& params, md::MeshFormat input_format,
                                                 std::string_view input, const std::string& idempotency_key) {
  if (!idempotency_key.empty()) {
    if (std::shared_ptr<Job> first = find_by_key(idempotency_key)) return Created{first, true};
  }
  auto job = std::make_shared<Job>();
  job->id = random_job_id();
  job->params = params;
  job->input_format = input_format;
  job->input_bytes = input.size();
  job->created = Clock::now();
  job->idempotency_key = idempotency_key;
  if (auto it = params.method.values.find("iterations"); it != params.method.values.end())
    job->total_iterations = static_cast<int>(it->second);
  const fs::path dir = job_dir(job->id);
  std::error_code ec;
  if (!fs::create_directories(dir, ec) || ec) {
    const std::string message = "cannot create the job folder: " + ec.message();
    if (ec == std::errc::no_space_on_device) return md::ResourceExhausted(message);
    return md::Unavailable(message);
  }
  md::Status stored = write_atomic(dir / (std::string("input.") + md::format_name(input_format)), input);
  if (stored.ok()) stored = save(*job);
  if (!stored.ok()) {
    fs::remove_all(dir, ec);
    return stored;
  }
  std::unique_lock<std::mutex> lock(mutex_);
  if (!idempotency_key.empty()) {
    const auto [it, inserted] = keys_.emplace(idempotency_key, job->id);
    if (!inserted) {  // a request with the same key won the race while this one was writing
      std::shared_ptr<Job> first = jobs_.at(it->second);
      lock.unlock();
      fs::remove_all(dir, ec);
      return Created{first, true};
    }
  }
  jobs_[job->id] = job;
  return Created{job, false};
}

std::shared_ptr<Job> JobStore::find(const std::string& id) const {
  if (!is_valid_job_id(id)) return nullptr;
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = jobs_.find(id);
  return it == jobs_.end() ? nullptr : it->second;
}

md::Status JobStore::save(const Job& job) {
  std::lock_guard<std::mutex> io(job.io_mutex);
  if (job.deleted) return md::Status::Ok();
  return write_atomic(job_dir(job.id) / "job.json", to_wire(record_of(job)));
}

md::Status JobStore::save_result(Job& job, const std::string& bytes) {
  {
    std::lock_guard<std::mutex> io(job.io_mutex);
    if (job.deleted) return md::Status(md::StatusCode::kCancelled, "the job was deleted");
    MD_RETURN_IF_ERROR(write_atomic(result_path(job), bytes));
  }
  std::lock_guard<std::mutex> lock(job.mutex);
  job.result_bytes = bytes.size();
  return md::Status::Ok();
}

fs::path JobStore::result_path(const Job& job) const {
  return job_dir(job.id) / (std::string("result.") + md::format_name(job.params.output));
}

std::shared_ptr<const ByteSource> JobStore::open_result(const Job& job) const {
  const int fd = ::open(result_path(job).c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return nullptr;
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    ::close(fd);
    return nullptr;
  }
  return std::make_shared<FileSource>(fd, static_cast<std::size_t>(st.st_size));
}

bool JobStore::writable() const {
  std::lock_guard<std::mutex> lock(probe_mutex_);
  const auto now = std::chrono::steady_clock::now();
  if (now - probed_at_ < std::chrono::seconds(1)) return probe_ok_;
  probed_at_ = now;
  const fs::path probe = options_.data_dir / ".ready-probe";
  probe_ok_ = write_atomic(probe, std::string(4096, '\0')).ok();  // a page, as a record or an upload needs
  ::unlink(probe.c_str());
  return probe_ok_;
}

md::StatusOr<std::string> JobStore::read_input(const Job& job) const {
  std::string bytes;
  if (!read_whole(job_dir(job.id) / (std::string("input.") + md::format_name(job.input_format)), bytes))
    return md::Status(md::StatusCode::kInternal, "the job's input file is missing");
  return bytes;
}

void JobStore::remove(const std::string& id) {
  std::shared_ptr<Job> job;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = jobs_.find(id);
    if (it == jobs_.end()) return;
    job = it->second;
    jobs_.erase(it);
    if (auto key = keys_.find(job->idempotency_key); key != keys_.end() && key->second == id)
      keys_.erase(key);
  }
  std::lock_guard<std::mutex> io(job->io_mutex);
  job->deleted = true;
  std::error_code ec;
  fs::remove_all(job_dir(id), ec);
}

std::size_t JobStore::expire(Clock::time_point now) {
  std::vector<std::string> old;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& [id, job] : jobs_) {
      std::lock_guard<std::mutex> job_lock(job->mutex);
      if (is_terminal(job->state) && job->finished && now - *job->finished > options_.retention)
        old.push_back(id);
    }
  }
  for (const std::string& id : old) remove(id);
  return old.size();
}

std::map<JobState, std::size_t> JobStore::count_by_state() const {
  std::map<JobState, std::size_t> counts;
  std::lock_guard<std::mutex> lock(mutex_);
  for (const auto& [id, job] : jobs_) {
    std::lock_guard<std::mutex> job_lock(job->mutex);
    ++counts[job->state];
  }
  return counts;
}

std::size_t JobStore::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return jobs_.size();
}

}  // namespace mds
