// What every benchmark prints with its figures: machine, threads, build type.
#pragma once

#include <fstream>
#include <string>
#include <thread>

#include "util/parallel.h"

namespace md::bench {

inline std::string cpu_model() {
  std::ifstream f("/proc/cpuinfo");
  for (std::string line; std::getline(f, line);)
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown CPU";
}

inline std::string machine_line(int threads) {
  return "machine: " + cpu_model() + ", " + std::to_string(std::thread::hardware_concurrency()) + " cores; threads: " +
         std::to_string(resolved_thread_count(threads)) + "; build: " + MESHDENOISE_BUILD_TYPE;
}

}  // namespace md::bench
