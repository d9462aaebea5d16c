// A private PostgreSQL server for the tests: Debian's postgresql (installed by
// scripts/setup.sh --test), initialised into a temporary folder, on a free loopback port with a
// socket folder of its own, stopped when the test program ends. PostgreSQL refuses to run as
// root, so as root it runs as the postgres user (runuser). Every test takes a fresh database.
#pragma once

#include <filesystem>
#include <string>

namespace md::test {

class PostgresServer {
 public:
  // The program's server, started on first use; `error()` says why when it could not be. Tests
  // run it without fsync (their data need not survive the machine); benchmarks with it
  // (`durable`), as a production server runs, so that their figures include the commits' cost.
  static PostgresServer& shared(bool durable = false);
  ~PostgresServer();

  bool running() const { return running_; }
  const std::string& error() const { return error_; }
  int port() const { return port_; }
  // A new, empty database; its libpq URI.
  std::string create_database();
  // Runs `sql` with psql on the database at `url`; its rows as "a|b" lines in `output`.
  int query(const std::string& url, const std::string& sql, std::string* output) const;

  bool stop();   // pg_ctl stop -m fast: the clients' connections break
  bool start();  // again, on the same port and data

 private:
  explicit PostgresServer(bool durable);
  int as_owner(const std::string& command, std::string* output = nullptr) const;

  std::filesystem::path dir_, bin_;
  int port_ = 0;
  int databases_ = 0;
  bool running_ = false;
  bool durable_ = false;
  std::string error_;
};

// True when the server tests run against PostgreSQL (MESHDENOISE_TEST_BACKEND=postgres): the
// fixture then passes every server a fresh database of the shared test server.
bool testing_postgres();

}  // namespace md::test
