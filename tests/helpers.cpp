#include "helpers.h"

#include "io/file_bytes.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace md::test {

std::filesystem::path source_dir() { return MESHDENOISE_SOURCE_DIR; }

std::filesystem::path shared_dir() {
  if (const char* env = std::getenv("MESHDENOISE_SHARED_DIR"); env && *env) {
    return std::filesystem::is_directory(env) ? std::filesystem::path(env) : std::filesystem::path();
  }
  const std::filesystem::path beside = source_dir().parent_path() / "shared";
  return std::filesystem::is_directory(beside / "data") ? beside : std::filesystem::path();
}

std::string read_file(const std::filesystem::path& path) {
  std::string bytes;
  read_file_bytes(path.string(), bytes);
  return bytes;
}

void write_file(const std::filesystem::path& path, const std::string& bytes) {
  write_file_bytes(path.string(), bytes);
}

int run_command(const std::string& command, std::string* output) {
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return -1;
  std::string out;
  char buf[4096];
  for (std::size_t n; (n = fread(buf, 1, sizeof buf, pipe)) > 0;) out.append(buf, n);
  const int status = pclose(pipe);
  if (output) *output = out;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

double max_deviation_over_diagonal(const TriMesh& a, const TriMesh& b) {
  double worst = 0.0;
  for (std::size_t i = 0; i < a.positions.size(); ++i)
    worst = std::max(worst, (a.positions[i] - b.positions[i]).norm());
  return worst / bounding_box_diagonal(a.positions);
}

}  // namespace md::test
