// Where jobs live: the interface the API and the workers use, with two implementations chosen at
// start (DiskJobStore, the embedded default; PgJobStore, shared by a cluster of replicas). Every
// call takes and returns plain snapshots (JobRecord); every change is announced on the JobEvents
// the store was given. Failures are core Statuses: kNotFound (no such job, or no longer the
// caller's), kUnavailable (try again: the store cannot be reached or written), kResourceExhausted
// (no space).
#pragma once

#include <cstddef>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "job_record.h"
#include "util/status.h"

namespace mds {

// Bytes read in pieces, so that a large result is sent without being held in memory. Stays
// readable to the end even when its job is deleted meanwhile.
class ByteSource {
 public:
  virtual ~ByteSource() = default;
  virtual std::size_t size() const = 0;
  // Appends up to `n` bytes from `offset` to `out`; false on a read error.
  virtual bool read(std::size_t offset, std::size_t n, std::string& out) const = 0;
};

struct NewJob {
  JobParams params;
  md::MeshFormat input_format = md::MeshFormat::kGlb;
  std::string_view input;
  std::string idempotency_key;      // empty: none
  std::size_t queue_capacity = 64;  // refused (kUnavailable) with this many jobs queued (in the cluster)
};

// What a worker's heartbeat learns of the jobs it runs.
struct Heartbeat {
  std::vector<std::string> cancel;  // DELETE was asked: stop, and record it cancelled
  std::vector<std::string> lost;    // no longer this worker's (lease lost, deleted): stop, record nothing
};

// One page of a listing: the jobs, and where the next page starts when there are more.
struct JobPage {
  std::vector<JobRecord> jobs;
  std::optional<JobCursor> next;
};

class JobStore {
 public:
  virtual ~JobStore() = default;

  // --- The API's side ---
  // A new queued job, its input stored. With an idempotency key a job already has, that job
  // instead (`existed`; the caller compares the requests): one job per key, also when two
  // requests with it race.
  struct Created {
    JobRecord job;
    bool existed = false;
  };
  virtual md::StatusOr<Created> create(const NewJob& job) = 0;
  virtual md::StatusOr<JobRecord> get(const std::string& id) = 0;
  virtual md::StatusOr<std::optional<JobRecord>> find_by_key(const std::string& idempotency_key) = 0;
  virtual md::StatusOr<std::string> read_input(const std::string& id) = 0;
  // The most recent jobs, newest first (JobCursor's order): at most `limit`, those listed after
  // `after` when it is given.
  virtual md::StatusOr<JobPage> list(std::size_t limit, const std::optional<JobCursor>& after) = 0;
  // kNotFound when the job has no result (not succeeded, expired or deleted).
  virtual md::StatusOr<std::shared_ptr<const ByteSource>> open_result(const std::string& id) = 0;
  // Queued: cancelled at once. Running: cancel_requested, and its worker stops at its next
  // heartbeat. Finished: unchanged. Returns the record after.
  virtual md::StatusOr<JobRecord> cancel(const std::string& id) = 0;
  virtual md::Status remove(const std::string& id) = 0;  // the job and its bytes, for good
  virtual md::StatusOr<std::size_t> expire() = 0;        // removes finished jobs past the retention
  virtual md::StatusOr<std::map<JobState, std::size_t>> count_by_state() = 0;
  virtual md::Status ready() = 0;  // whether a submission could be stored now

  // --- The workers' side ---
  // The oldest queued job, now running as `owner`'s (attempts counted); none when none is queued.
  virtual md::StatusOr<std::optional<JobRecord>> claim(const std::string& owner) = 0;
  // Progress of a running job (stage, iterations, progress) by the worker that claimed it
  // (renewing its lease); true when a cancellation was asked since (the worker stops), and
  // kNotFound when the job is no longer that worker's.
  virtual md::StatusOr<bool> update(const JobRecord& job) = 0;
  // Renews the lease of `running` (ids of `owner`'s jobs) and says which to stop. Also puts
  // back the jobs of workers whose lease ran out (or fails them after their last attempt).
  virtual md::StatusOr<Heartbeat> heartbeat(const std::string& owner,
                                            const std::vector<std::string>& running) = 0;
  // The end of a run: the record's terminal state, error and statistics, and for a success its
  // result, made visible together. kNotFound when the job is no longer this worker's.
  virtual md::Status finish(const JobRecord& job, const std::string* result) = 0;
  // A run given up without an outcome (shutdown): the job is queued again, this attempt not counted.
  virtual md::Status release(const JobRecord& job) = 0;
};

}  // namespace mds
