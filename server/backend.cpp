#include "backend.h"

#include <thread>

#include "disk_job_store.h"
#include "log.h"
#include "pg/pg_job_events.h"
#include "pg/pg_job_store.h"
#include "pg/pg_pool.h"

namespace mds {

Backend::Backend() = default;
Backend::Backend(Backend&&) noexcept = default;
Backend::~Backend() = default;

namespace {

md::StatusOr<Backend> open_disk(const ServerConfig& config) {
  Backend backend;
  backend.events = std::make_unique<LocalJobEvents>();
  auto store = std::make_unique<DiskJobStore>(
      DiskStoreOptions{config.data_dir, std::chrono::seconds(config.retention_seconds), config.max_attempts},
      *backend.events);
  MD_ASSIGN_OR_RETURN(backend.queued, store->open());
  backend.store = std::move(store);
  backend.description = "data " + config.data_dir;
  return backend;
}

// The URI without its password, for the log.
std::string redacted(const std::string& url) {
  const std::size_t scheme = url.find("://"), at = url.find('@');
  if (scheme == std::string::npos || at == std::string::npos) return url;
  const std::size_t colon = url.find(':', scheme + 3);
  if (colon == std::string::npos || colon > at) return url;
  return url.substr(0, colon) + ":***" + url.substr(at);
}

md::StatusOr<Backend> open_postgres(const ServerConfig& config) {
  Backend backend;
  // Workers, the heartbeat, event announcements and the requests that read jobs.
  backend.pool = std::make_unique<PgPool>(config.database_url, static_cast<std::size_t>(config.workers) + 8);
  // A database that starts with the replicas (compose, a restarted node) gets half a minute.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  for (md::Status migrated;;) {
    migrated = migrate_schema(*backend.pool);
    if (migrated.ok()) break;
    if (migrated.code() != md::StatusCode::kUnavailable || std::chrono::steady_clock::now() > deadline)
      return migrated;
    log_warn("waiting for the database: " + migrated.message());
    std::this_thread::sleep_for(std::chrono::seconds(1));
  }
  MD_RETURN_IF_ERROR(backend.pool->open_all());
  backend.events = std::make_unique<PgJobEvents>(config.database_url, *backend.pool);
  PgStoreOptions options;
  options.retention = std::chrono::seconds(config.retention_seconds);
  options.lease = std::chrono::seconds(config.lease_seconds);
  options.max_attempts = config.max_attempts;
  backend.store = std::make_unique<PgJobStore>(options, *backend.pool);
  MD_ASSIGN_OR_RETURN(auto counts, backend.store->count_by_state());
  backend.queued = counts[JobState::kQueued];
  backend.progress_interval = std::chrono::milliseconds(250);  // a few writes a second per job
  backend.description = "database " + redacted(config.database_url);
  return backend;
}

}  // namespace

md::StatusOr<Backend> open_backend(const ServerConfig& config) {
  return config.database_url.empty() ? open_disk(config) : open_postgres(config);
}

}  // namespace mds
