// Starts the real meshdenoise-server binary on a free loopback port for a test and stops it.
#pragma once

#include <signal.h>
#include <sys/types.h>

#include <filesystem>
#include <string>
#include <vector>

namespace md::test {

class ServerProcess {
 public:
  // Starts `bin_dir/meshdenoise-server --host 127.0.0.1 --port 0 --data-dir DATA args...` and
  // waits (up to 10 s) for its "listening on" line.
  ServerProcess(const std::filesystem::path& data_dir, std::vector<std::string> args = {});
  ~ServerProcess();  // SIGKILL if still running

  int port() const { return port_; }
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
std::filesystem::path make_temp_dir(const std::string& name);

}  // namespace md::test
