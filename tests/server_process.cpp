#include "server_process.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <thread>

#include "helpers.h"

namespace md::test {

std::filesystem::path bin_dir() { return MESHDENOISE_BIN_DIR; }

std::filesystem::path make_temp_dir(const std::string& name) {
  std::string pattern = (std::filesystem::temp_directory_path() / ("meshdenoise_" + name + "_XXXXXX")).string();
  return mkdtemp(pattern.data());
}

ServerProcess::ServerProcess(const std::filesystem::path& data_dir, std::vector<std::string> args) {
  log_path_ = data_dir.string() + ".log";
  out_path_ = data_dir.string() + ".out";
  std::vector<std::string> argv = {(bin_dir() / "meshdenoise-server").string(), "--host", "127.0.0.1", "--port", "0",
                                   "--data-dir", data_dir.string()};
  argv.insert(argv.end(), args.begin(), args.end());
  std::error_code ec;
  std::filesystem::remove(out_path_, ec);  // an earlier run's "listening" line must not be read
  pid_ = fork();
  if (pid_ == 0) {
    const int out = ::open(out_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int err = ::open(log_path_.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    dup2(out, 1);
    dup2(err, 2);
    std::vector<char*> cargv;
    for (std::string& a : argv) cargv.push_back(a.data());
    cargv.push_back(nullptr);
    execv(cargv[0], cargv.data());
    _exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (std::chrono::steady_clock::now() < deadline) {
    const std::string out = read_file(out_path_);
    const std::size_t at = out.find("listening on http://127.0.0.1:");
    if (at != std::string::npos && out.find('\n', at) != std::string::npos) {
      port_ = std::stoi(out.substr(at + 30));
      return;
    }
    if (waitpid(pid_, nullptr, WNOHANG) == pid_) break;  // exited early
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

ServerProcess::~ServerProcess() {
  if (pid_ > 0) stop(SIGKILL, 5);
}

int ServerProcess::stop(int sig, int timeout_s) {
  if (pid_ <= 0) return -1;
  kill(pid_, sig);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(timeout_s);
  int status = 0;
  while (std::chrono::steady_clock::now() < deadline) {
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  kill(pid_, SIGKILL);
  waitpid(pid_, &status, 0);
  pid_ = -1;
  return -1;
}

std::string ServerProcess::log() const { return read_file(log_path_); }

}  // namespace md::test
