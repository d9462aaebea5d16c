#include "postgres_server.h"

#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <glob.h>
#include <cstdlib>

#include "helpers.h"
#include "server_process.h"

namespace md::test {

namespace fs = std::filesystem;

namespace {

// A port nobody listens on now (the kernel's pick for a socket bound to port 0).
int free_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof a;
  int port = 0;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 &&
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) == 0)
    port = ntohs(a.sin_port);
  ::close(fd);
  return port;
}

fs::path postgres_bin_dir() {
  glob_t found{};
  fs::path dir;
  if (::glob("/usr/lib/postgresql/*/bin/initdb", 0, nullptr, &found) == 0 && found.gl_pathc > 0)
    dir = fs::path(found.gl_pathv[found.gl_pathc - 1]).parent_path();  // the newest version
  ::globfree(&found);
  return dir;
}

}  // namespace

bool testing_postgres() {
  const char* backend = std::getenv("MESHDENOISE_TEST_BACKEND");
  return backend && std::string(backend) == "postgres";
}

PostgresServer& PostgresServer::shared(bool durable) {
  static PostgresServer server(durable);
  return server;
}

int PostgresServer::as_owner(const std::string& command, std::string* output) const {
  const std::string run_as = ::geteuid() == 0 ? "runuser -u postgres -- " : "";
  return run_command(run_as + command + " 2>&1", output);
}

PostgresServer::PostgresServer(bool durable) : durable_(durable) {
  bin_ = postgres_bin_dir();
  if (bin_.empty()) {
    error_ = "PostgreSQL is not installed (/usr/lib/postgresql/*/bin/initdb): run scripts/setup.sh --test";
    return;
  }
  dir_ = make_temp_dir("postgres");
  if (::geteuid() == 0 && run_command("chown postgres " + dir_.string()) != 0) {
    error_ = "cannot give " + dir_.string() + " to the postgres user";
    return;
  }
  std::string out;
  if (as_owner(
          (bin_ / "initdb").string() + " -D " + (dir_ / "data").string() + " -A trust -U postgres -E UTF8",
          &out) != 0) {
    error_ = "initdb failed: " + out;
    return;
  }
  port_ = free_port();
  if (!start()) error_ = "pg_ctl start failed: " + read_file(dir_ / "log");
}

PostgresServer::~PostgresServer() {
  if (running_) stop();
  std::error_code ec;
  if (!dir_.empty()) fs::remove_all(dir_, ec);
}

bool PostgresServer::start() {
  const std::string options = "-p " + std::to_string(port_) + " -k " + dir_.string() +
                              " -c listen_addresses=127.0.0.1 -c max_connections=200" +
                              (durable_ ? "" : " -c fsync=off");
  running_ = as_owner((bin_ / "pg_ctl").string() + " -D " + (dir_ / "data").string() + " -o '" + options +
                      "' -l " + (dir_ / "log").string() + " -w -t 30 start") == 0;
  return running_;
}

bool PostgresServer::stop() {
  const bool stopped = as_owner((bin_ / "pg_ctl").string() + " -D " + (dir_ / "data").string() +
                                " -m fast -w -t 30 stop") == 0;
  running_ = !stopped;
  return stopped;
}

std::string PostgresServer::create_database() {
  const std::string name =
      "meshdenoise_test_" + std::to_string(::getpid()) + "_" + std::to_string(++databases_);
  std::string out;
  if (as_owner(
          (bin_ / "createdb").string() + " -h 127.0.0.1 -p " + std::to_string(port_) + " -U postgres " + name,
          &out) != 0)
    return "";
  return "postgresql://postgres@127.0.0.1:" + std::to_string(port_) + "/" + name;
}

int PostgresServer::query(const std::string& url, const std::string& sql, std::string* output) const {
  return run_command((bin_ / "psql").string() + " -At -d '" + url + "' -c \"" + sql + "\"", output);
}

}  // namespace md::test
