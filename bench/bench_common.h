// What every benchmark prints with its figures: machine, threads, build type.
#pragma once

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "denoise/method_registry.h"
#include "io/file_bytes.h"
#include "io/simple_formats.h"
#include "util/parallel.h"

namespace md::bench {

inline std::string cpu_model() {
  std::ifstream f("/proc/cpuinfo");
  for (std::string line; std::getline(f, line);)
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown CPU";
}

inline std::string machine_line(int threads) {
  return "machine: " + cpu_model() + ", " + std::to_string(std::thread::hardware_concurrency()) +
         " cores; threads: " + std::to_string(resolved_thread_count(threads)) +
         "; build: " + MESHDENOISE_BUILD_TYPE;
}

// "a,b,c" -> methods; an unknown name is reported on stderr and gives nullopt.
inline std::optional<std::vector<const MethodSpec*>> parse_methods(const std::string& comma_separated) {
  std::vector<const MethodSpec*> methods;
  std::stringstream list(comma_separated);
  for (std::string name; std::getline(list, name, ',');) {
    const MethodSpec* m = find_method(name);
    if (!m) {
      std::fprintf(stderr, "unknown method %s\n", name.c_str());
      return std::nullopt;
    }
    methods.push_back(m);
  }
  return methods;
}

// An OFF file (of ../shared, say), or nothing with the reason in `why`.
inline std::optional<TriMesh> read_off_file(const std::filesystem::path& path, std::string& why) {
  std::string bytes;
  if (!read_file_bytes(path.string(), bytes)) return why = "no readable file " + path.string(), std::nullopt;
  auto mesh = read_off(bytes);
  if (!mesh.ok()) return why = path.string() + ": " + mesh.status().message(), std::nullopt;
  return std::move(mesh).value();
}

}  // namespace md::bench
