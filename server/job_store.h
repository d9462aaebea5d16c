// The embedded job store: one folder per job under <data_dir>/jobs/<id>/ holding the upload
// (input.<fmt>), the job record (job.json) and the result (result.<fmt>). Every file is written
// atomically (temporary file, fsync, rename, fsync of the folder), so after a crash a file is
// either whole or absent. Paths are built only from ids this store generated.
#pragma once

#include <chrono>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "job.h"
#include "util/status.h"

namespace mds {

struct StoreOptions {
  std::filesystem::path data_dir = "data";    // created if missing
  std::chrono::seconds retention{24 * 3600};  // finished jobs are deleted this long after finishing
};

// Why a write failed, for the HTTP status: no space (507) or any other I/O failure (503).
// Bytes read in pieces, so that a large result is sent without being held in memory.
class ByteSource {
 public:
  virtual ~ByteSource() = default;
  virtual std::size_t size() const = 0;
  // Appends up to `n` bytes from `offset` to `out`; false on a read error.
  virtual bool read(std::size_t offset, std::size_t n, std::string& out) const = 0;
};

class JobStore {
 public:
  explicit JobStore(StoreOptions options);

  // Creates the folders and loads the jobs already there. Jobs that were queued come back
  // queued (returned, oldest first, for the queue); jobs that were running fail with the
  // reason "interrupted"; a result without a finished record is discarded.
  md::StatusOr<std::vector<std::shared_ptr<Job>>> open();

  // A new queued job with a fresh 128-bit random id; its input and record are on disk when
  // this returns. With an idempotency key that a job kept by the store already has, that job
  // instead (`existed`; the caller compares the requests): one job per key, also when two
  // requests with it race. kResourceExhausted when the disk is full, kUnavailable when it
  // cannot be written otherwise.
  struct Created {
    std::shared_ptr<Job> job;
    bool existed = false;
  };
  md::StatusOr<Created> create(const JobParams& params, md::MeshFormat input_format, std::string_view input,
                               const std::string& idempotency_key = "");

  std::shared_ptr<Job> find(const std::string& id) const;  // null for unknown or malformed ids
  std::shared_ptr<Job> find_by_key(const std::string& idempotency_key) const;  // null when no job has it

  // Persists the job's record (after a state change). Returns false on an I/O failure. A job
  // removed meanwhile is not written again.
  md::Status save(const Job& job);
  md::Status save_result(Job& job, const std::string& bytes);  // kCancelled when the job was deleted
  // The result, open: it stays readable to the end even if the job is removed meanwhile.
  // Null when there is none (not finished, expired or deleted).
  std::shared_ptr<const ByteSource> open_result(const Job& job) const;
  md::StatusOr<std::string> read_input(const Job& job) const;
  // Whether a write to the data folder succeeds now (a small probe file, at most once a second).
  bool writable() const;

  void remove(const std::string& id);         // the job and its files, for good
  std::size_t expire(Clock::time_point now);  // removes finished jobs past the retention
  std::map<JobState, std::size_t> count_by_state() const;
  std::size_t size() const;

 private:
  std::filesystem::path job_dir(const std::string& id) const;
  std::filesystem::path result_path(const Job& job) const;
  std::shared_ptr<Job> load(const std::filesystem::path& dir);

  StoreOptions options_;
  mutable std::mutex mutex_;
  std::map<std::string, std::shared_ptr<Job>> jobs_;
  std::map<std::string, std::string> keys_;  // idempotency key -> job id, for the jobs in jobs_
  mutable std::mutex probe_mutex_;
  mutable std::chrono::steady_clock::time_point probed_at_{};
  mutable bool probe_ok_ = true;
};

// 32 lowercase hex digits from 128 bits of the OS random source.
std::string random_job_id();
bool is_valid_job_id(const std::string& id);

}  // namespace mds
