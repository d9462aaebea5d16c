// Starts the real meshdenoise-server binary on a free loopback port for a test and stops it.
#pragma once

#include <signal.h>
#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include "io/mesh_io.h"

namespace md::test {

class ServerProcess {
 public:
  // Starts `bin_dir/meshdenoise-server --host 127.0.0.1 --port 0 --data-dir DATA args...` and
  // waits (up to 10 s) for its "listening on" line.
  ServerProcess(const std::filesystem::path& data_dir, std::vector<std::string> args = {});
  ~ServerProcess();  // SIGKILL if still running

  int port() const { return port_; }
  pid_t pid() const { return pid_; }
  bool running() const { return port_ > 0; }
  // Sends `sig` and waits up to `timeout_s` for the exit; returns the exit status (or -1).
  int stop(int sig = SIGTERM, int timeout_s = 30);
  std::string log() const;  // what the server wrote to stderr

 private:
  pid_t pid_ = -1;
  int port_ = -1;
  std::filesystem::path log_path_, out_path_;
};

std::filesystem::path bin_dir();

using SteadyClock = std::chrono::steady_clock;
inline double seconds_since(SteadyClock::time_point t) {
  return std::chrono::duration<double>(SteadyClock::now() - t).count();
}

// A noisy subdivided octahedron as a file of `format`, written by our own writer (so no
// ../shared is needed): levels 3 = 512 triangles, 4 = 2048, 5 = 8192, 6 = 32768.
std::string noisy_octahedron_file(MeshFormat format, int levels = 3, uint32_t seed = 1);

// One loopback TCP connection spoken to byte by byte, for what an HTTP client library hides:
// requests with lying or huge lengths, bodies cut off, answers that come before the body.
class RawConnection {
 public:
  // `source`: the local address to connect from (another loopback address, 127.0.0.2, is
  // another client to the server's per-address limits).
  explicit RawConnection(int port, const char* source = nullptr);
  bool connected() const { return fd_ >= 0; }
  ~RawConnection();
  bool send(const std::string& bytes);  // false when the server closed or reset the connection
  struct Response {
    int status = 0;  // 0: no (complete) answer within the timeout, or the connection closed
    std::string head, body;
  };
  // Reads one answer: status line, headers, and a body of its Content-Length.
  Response read_response(int timeout_ms = 5000);
  bool closed_by_server(int timeout_ms = 2000);            // true when the server closes within the timeout
  const std::string& received() const { return buffer_; }  // read and not yet taken by read_response
  void close();

 private:
  bool fill(std::chrono::steady_clock::time_point deadline);  // reads more into buffer_
  int fd_ = -1;
  std::string buffer_;
};

// Open file descriptors and threads of process `pid`, from /proc.
int open_fd_count(pid_t pid);
long rss_kib(pid_t pid);  // resident memory (VmRSS)
int thread_count(pid_t pid);
std::filesystem::path make_temp_dir(const std::string& name);

}  // namespace md::test
