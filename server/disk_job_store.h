// The embedded job store: one folder per job under <data_dir>/jobs/<id>/ holding the upload
// (input.<fmt>), the job record (job.json) and the result (result.<fmt>); the queue and the live
// progress in memory. Every file is written atomically (temporary file, fsync, rename, fsync of
// the folder), so after a crash a file is either whole or absent. Paths are built only from ids
// this store generated. One process only: several replicas share a PgJobStore instead.
#pragma once

#include <chrono>
#include <deque>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "job_events.h"
#include "job_store.h"

namespace mds {

struct DiskStoreOptions {
  std::filesystem::path data_dir = "data";    // created if missing
  std::chrono::seconds retention{24 * 3600};  // finished jobs are deleted this long after finishing
  int max_attempts = 3;                       // runs cut off by a restart before a job fails
};

class DiskJobStore final : public JobStore {
 public:
  DiskJobStore(DiskStoreOptions options, JobEvents& events);

  // Creates the folders and loads the jobs already there. Queued jobs come back queued, in the
  // order they came; jobs that were running are queued again (or fail once they have had
  // max_attempts runs); a result without a finished record is discarded. Returns how many
  // jobs are queued.
  md::StatusOr<std::size_t> open();

  md::StatusOr<Created> create(const NewJob& job) override;
  md::StatusOr<JobRecord> get(const std::string& id) override;
  md::StatusOr<std::optional<JobRecord>> find_by_key(const std::string& idempotency_key) override;
  md::StatusOr<std::string> read_input(const std::string& id) override;
  md::StatusOr<JobPage> list(std::size_t limit, const std::optional<JobCursor>& after) override;
  md::StatusOr<std::shared_ptr<const ByteSource>> open_result(const std::string& id) override;
  md::StatusOr<JobRecord> cancel(const std::string& id) override;
  md::Status remove(const std::string& id) override;
  md::StatusOr<std::size_t> expire() override;
  md::StatusOr<std::map<JobState, std::size_t>> count_by_state() override;
  md::Status ready() override;

  md::StatusOr<std::optional<JobRecord>> claim(const std::string& owner) override;
  md::StatusOr<bool> update(const JobRecord& job) override;
  md::StatusOr<Heartbeat> heartbeat(const std::string& owner,
                                    const std::vector<std::string>& running) override;
  md::Status finish(const JobRecord& job, const std::string* result) override;
  md::Status release(const JobRecord& job) override;

 private:
  struct Entry {
    JobRecord record;      // under mutex_
    std::mutex io;         // serialises writing this job's files with removing them
    bool deleted = false;  // under io: a record saved after a DELETE answered must not come back
  };

  std::filesystem::path job_dir(const std::string& id) const;
  std::filesystem::path input_path(const JobRecord& job) const;
  std::filesystem::path result_path(const JobRecord& job) const;
  std::shared_ptr<Entry> entry(const std::string& id) const;  // under mutex_; null when unknown
  // The entry of a running job that `job` (its owner and attempt) still holds; under mutex_.
  std::shared_ptr<Entry> owned(const JobRecord& job) const;
  void enqueue(const JobRecord& job);                      // under mutex_: in creation order
  md::Status write_record(const JobRecord& record) const;  // its job.json, atomically
  md::Status save(Entry& entry);                           // writes the record as it is now
  void save_or_warn(Entry& entry);  // save(), logging a failure (the change stands in memory)
  // Applies `change` to a copy of the record, writes that, then applies it in memory; the caller
  // holds entry.io. For the changes a restart must not take back once a client could read them.
  void write_then_apply(Entry& entry, const std::function<void(JobRecord&)>& change);
  void recover(JobRecord& job);  // open(): a job that was running when the server stopped

  DiskStoreOptions options_;
  JobEvents& events_;
  mutable std::mutex mutex_;
  std::map<std::string, std::shared_ptr<Entry>> jobs_;
  std::map<std::string, std::string> keys_;  // idempotency key -> job id, for the jobs in jobs_
  std::deque<std::string> queue_;            // ids of queued jobs, oldest first
  std::mutex probe_mutex_;
  std::chrono::steady_clock::time_point probed_at_{};
  bool probe_ok_ = true;
};

}  // namespace mds
