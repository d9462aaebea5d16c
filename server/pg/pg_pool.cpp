#include "pg_pool.h"

#include <pqxx/pqxx>

namespace mds {

namespace {

// SQLSTATE classes that mean "the server is not there now": connection exceptions (08),
// operator intervention such as a shutdown (57), insufficient resources (53).
bool is_transient(const std::string& sqlstate) {
  return sqlstate.rfind("08", 0) == 0 || sqlstate.rfind("57", 0) == 0 || sqlstate.rfind("53", 0) == 0;
}

}  // namespace

std::string one_line(const char* what) {
  std::string text;
  for (const char* p = what; *p; ++p) {
    const bool space = *p == '\n' || *p == '\t' || *p == '\r';
    if (space && (text.empty() || text.back() == ' ')) continue;
    text += space ? ' ' : *p;
  }
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text;
}

std::string with_connect_timeout(const std::string& url) {
  if (url.find("connect_timeout=") != std::string::npos) return url;
  return url + (url.find('?') == std::string::npos ? "?" : "&") + "connect_timeout=3";
}

PgPool::PgPool(std::string url, std::size_t size) : url_(with_connect_timeout(url)), size_(size) {}

PgPool::~PgPool() = default;

md::Status PgPool::run(const std::function<void(pqxx::connection&)>& work) {
  std::unique_ptr<pqxx::connection> connection;
  {
    std::unique_lock<std::mutex> lock(mutex_);
    const bool free =
        returned_.wait_for(lock, std::chrono::seconds(5), [&] { return !idle_.empty() || lent_ < size_; });
    if (!free) return md::Unavailable("the database is busy: no free connection; retry later");
    if (!idle_.empty()) {
      connection = std::move(idle_.back());
      idle_.pop_back();
    }
    ++lent_;
  }
  md::Status outcome;
  bool keep = true;
  try {
    if (!connection) connection = std::make_unique<pqxx::connection>(url_);
    work(*connection);
  } catch (const pqxx::broken_connection& e) {
    keep = false;
    outcome = md::Unavailable(std::string("the database cannot be reached: ") + one_line(e.what()));
  } catch (const pqxx::in_doubt_error& e) {
    keep = false;
    outcome = md::Unavailable(std::string("the database connection was lost during a commit: ") +
                              one_line(e.what()));
  } catch (const pqxx::sql_error& e) {
    keep = !is_transient(e.sqlstate());
    outcome =
        keep ? md::Status(md::StatusCode::kInternal, std::string("database error: ") + one_line(e.what()))
             : md::Unavailable(std::string("the database is not available: ") + one_line(e.what()));
  } catch (const pqxx::failure& e) {
    keep = false;
    outcome = md::Unavailable(std::string("database failure: ") + one_line(e.what()));
  }
  if (keep && connection && !connection->is_open()) keep = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    --lent_;
    if (keep && connection) idle_.push_back(std::move(connection));
  }
  returned_.notify_one();
  return outcome;
}

md::Status PgPool::open_all() {
  std::lock_guard<std::mutex> lock(mutex_);
  try {
    while (idle_.size() + lent_ < size_) idle_.push_back(std::make_unique<pqxx::connection>(url_));
  } catch (const pqxx::failure& e) {
    return md::Unavailable(std::string("the database cannot be reached: ") + one_line(e.what()));
  }
  return md::Status::Ok();
}

namespace {

// Each entry takes the schema from its index to the next version; never edit one that shipped.
const char* const kMigrations[] = {
    // 1: jobs, and their input and result bytes as large objects.
    R"sql(
CREATE TABLE meshdenoise_blobs (
  id text PRIMARY KEY,
  object oid NOT NULL,  -- a large object: written and read 4 MiB at a time, in binary
  bytes bigint NOT NULL,
  created timestamptz NOT NULL DEFAULT clock_timestamp(),
  orphaned timestamptz  -- its job was deleted: removed a while later, so open downloads finish
);
CREATE TABLE meshdenoise_jobs (
  id text PRIMARY KEY,
  state text NOT NULL,
  params jsonb NOT NULL,
  input_format text NOT NULL,
  input_bytes bigint NOT NULL,
  input_blob text NOT NULL REFERENCES meshdenoise_blobs(id),
  created timestamptz NOT NULL DEFAULT clock_timestamp(),
  started timestamptz,
  finished timestamptz,
  progress double precision NOT NULL DEFAULT 0,
  stage text NOT NULL DEFAULT 'queued',
  iteration integer NOT NULL DEFAULT 0,
  total_iterations integer NOT NULL DEFAULT 0,
  attempts integer NOT NULL DEFAULT 0,
  owner text,
  lease_expires timestamptz,
  cancel_requested boolean NOT NULL DEFAULT false,
  statistics jsonb,
  error jsonb,
  result_blob text REFERENCES meshdenoise_blobs(id),
  result_bytes bigint NOT NULL DEFAULT 0,
  idempotency_key text UNIQUE,
  version bigint NOT NULL DEFAULT 1
);
CREATE INDEX meshdenoise_jobs_queued ON meshdenoise_jobs (created, id) WHERE state = 'queued';
CREATE INDEX meshdenoise_jobs_running ON meshdenoise_jobs (lease_expires) WHERE state = 'running';
CREATE INDEX meshdenoise_jobs_finished ON meshdenoise_jobs (finished) WHERE finished IS NOT NULL;
-- For the retention sweep's "is this blob still a job's?"
CREATE INDEX meshdenoise_jobs_input_blob ON meshdenoise_jobs (input_blob);
CREATE INDEX meshdenoise_jobs_result_blob ON meshdenoise_jobs (result_blob);
)sql",
};

constexpr int kSchemaVersion = static_cast<int>(std::size(kMigrations));
constexpr long kMigrationLock = 0x6d646e73;  // "mdns": the advisory lock key of the migration

}  // namespace

md::Status migrate_schema(PgPool& pool) {
  md::Status refused;
  MD_RETURN_IF_ERROR(pool.run([&](pqxx::connection& c) {
    pqxx::nontransaction session(c);
    session.exec("SELECT pg_advisory_lock(" + std::to_string(kMigrationLock) + ")");
    try {
      session.exec("CREATE TABLE IF NOT EXISTS meshdenoise_schema (version integer NOT NULL)");
      const int current =
          session.exec1("SELECT coalesce(max(version), 0) FROM meshdenoise_schema")[0].as<int>();
      if (current > kSchemaVersion) {
        refused = md::Unavailable("the database's schema is version " + std::to_string(current) +
                                  ", newer than this server's " + std::to_string(kSchemaVersion) +
                                  ": upgrade this replica");
      }
      for (int v = current; v < kSchemaVersion && refused.ok(); ++v) {
        session.exec("BEGIN");
        session.exec(kMigrations[v]);
        session.exec("INSERT INTO meshdenoise_schema VALUES (" + std::to_string(v + 1) + ")");
        session.exec("COMMIT");
      }
    } catch (...) {
      session.exec("ROLLBACK");
      session.exec("SELECT pg_advisory_unlock_all()");
      throw;
    }
    session.exec("SELECT pg_advisory_unlock_all()");
  }));
  return refused;
}

}  // namespace mds
