// The job store and event fan-out the configuration asks for: the embedded disk store (one
// process), or the PostgreSQL store shared by replicas (--database-url).
#pragma once

#include <chrono>
#include <memory>

#include "config.h"
#include "job_events.h"
#include "job_store.h"

namespace mds {

class PgPool;

struct Backend {
  Backend();
  Backend(Backend&&) noexcept;
  ~Backend();
  std::unique_ptr<PgPool> pool;  // the database's connections (PostgreSQL only); outlives the others
  std::unique_ptr<JobEvents> events;
  std::unique_ptr<JobStore> store;
  std::chrono::milliseconds progress_interval{0};  // least time between a job's progress writes
  std::size_t queued = 0;                          // jobs waiting when it was opened
  std::string description;                         // for the start-up line
};

md::StatusOr<Backend> open_backend(const ServerConfig& config);

}  // namespace mds
