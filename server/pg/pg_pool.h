// Connections to the shared PostgreSQL job store (libpqxx): a small pool that opens them when
// needed, drops one that broke, and turns every failure into a core Status, so that a database
// that is down or restarting is a kUnavailable (503 + Retry-After) and never an exception that
// escapes. The only place in server/ that knows how the database is reached.
#pragma once

#include <chrono>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <pqxx/connection>

#include "util/status.h"

namespace mds {

class PgPool {
 public:
  // `url`: a libpq connection URI; a connect timeout is added when it names none, so that an
  // unreachable host fails a request within seconds instead of hanging it.
  PgPool(std::string url, std::size_t size);
  ~PgPool();

  // Runs `work` on a pooled connection (in whatever transactions it opens). A lost or refused
  // connection, a server shutting down or a commit of unknown outcome is kUnavailable; any
  // other database error kInternal with its message; no free connection within a few seconds
  // kUnavailable.
  md::Status run(const std::function<void(pqxx::connection&)>& work);

  // Opens every connection now, so that a replica holds the same number of connections (and
  // descriptors) from its start, whatever its load; a broken one is opened again when needed.
  md::Status open_all();

  const std::string& url() const { return url_; }

 private:
  std::string url_;
  std::size_t size_;
  std::mutex mutex_;
  std::condition_variable returned_;
  std::vector<std::unique_ptr<pqxx::connection>> idle_;
  std::size_t lent_ = 0;  // connections out of idle_ (open or about to be)
};

// A libpq message (which ends in a newline and may hold several lines) as one line.
std::string one_line(const char* what);

// The URI with connect_timeout=3 when it has none.
std::string with_connect_timeout(const std::string& url);

// Creates or migrates the schema to the version this build knows, under an advisory lock, so
// that replicas starting together migrate once. Fails (kUnavailable) when the database cannot
// be reached, and refuses a schema newer than this build.
md::Status migrate_schema(PgPool& pool);

}  // namespace mds
