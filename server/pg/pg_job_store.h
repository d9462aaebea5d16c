// The job store of a cluster: every replica's API and workers share one PostgreSQL database.
// One row per job (meshdenoise_jobs) holds its record; its input and result are large objects
// (meshdenoise_blobs), written and read 4 MiB at a time in binary, so that no side holds a large
// mesh twice; an upload is stored with its job row, and a result with its job's success, in
// one transaction. Workers claim the oldest queued job with FOR UPDATE SKIP
// LOCKED and hold it by a lease they renew; a job whose lease runs out is queued again (or
// fails after its last attempt) by whichever replica's heartbeat sees it first. Every change is
// announced with NOTIFY in its own transaction (PgJobEvents).
#pragma once

#include <chrono>
#include <memory>
#include <mutex>
#include <string>

#include "job_store.h"
#include "pg_pool.h"

namespace pqxx {
class dbtransaction;
}

namespace mds {

struct PgStoreOptions {
  std::chrono::seconds retention{24 * 3600};  // finished jobs are deleted this long after finishing
  std::chrono::seconds lease{15};             // a running job not renewed for this long is run again
  int max_attempts = 3;                       // runs cut off by a lost replica before a job fails
  std::size_t chunk_bytes = 4u << 20;         // bytes written or read in one large-object call
};

class PgJobStore final : public JobStore {
 public:
  PgJobStore(PgStoreOptions options, PgPool& pool);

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
  std::string write_blob(pqxx::dbtransaction& tx, std::string_view bytes);  // in `tx`; its id
  md::StatusOr<std::optional<JobRecord>> select_one(const std::string& where, const std::string& value);
  std::size_t requeue_expired(pqxx::connection& c);  // heartbeat(): the jobs of lost workers

  PgStoreOptions options_;
  PgPool& pool_;
  std::mutex probe_mutex_;
  std::chrono::steady_clock::time_point probed_at_{};
  md::Status probe_;
};

}  // namespace mds
