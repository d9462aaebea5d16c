// The programs set for themselves what the C library and OpenMP read only at start
// (util/process_settings.h): the real server's environment, read from /proc while it runs.
#include "helpers.h"
#include "server_process.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <map>
#include <optional>
#include <sstream>

namespace md {
namespace {

std::map<std::string, std::string> environment_of(pid_t pid) {
  std::map<std::string, std::string> vars;
  std::istringstream all(test::read_file("/proc/" + std::to_string(pid) + "/environ"));
  for (std::string entry; std::getline(all, entry, '\0');)
    if (const auto eq = entry.find('='); eq != std::string::npos)
      vars[entry.substr(0, eq)] = entry.substr(eq + 1);
  return vars;
}

// Sets (or, with nullptr, removes) an environment variable for the life of a test.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    value ? ::setenv(name, value, 1) : ::unsetenv(name);
  }
  ~ScopedEnv() { old_ ? ::setenv(name_, old_->c_str(), 1) : ::unsetenv(name_); }

 private:
  const char* name_;
  std::optional<std::string> old_;
};

TEST(ProcessSettings, TheServerWaitsPassivelyAndAsksForHugePages) {
  ScopedEnv policy("OMP_WAIT_POLICY", nullptr), spin("GOMP_SPINCOUNT", nullptr),
      tunables("GLIBC_TUNABLES", nullptr);
  test::ServerProcess server(test::make_temp_dir("settings"));
  ASSERT_TRUE(server.running()) << server.log();
  const auto vars = environment_of(server.pid());
  EXPECT_EQ(vars.count("OMP_WAIT_POLICY") ? vars.at("OMP_WAIT_POLICY") : "", "passive");
  EXPECT_EQ(vars.count("GLIBC_TUNABLES") ? vars.at("GLIBC_TUNABLES") : "", "glibc.malloc.hugetlb=1");
}

TEST(ProcessSettings, WhatTheEnvironmentSetsIsLeftAlone) {
  ScopedEnv policy("OMP_WAIT_POLICY", nullptr), spin("GOMP_SPINCOUNT", "10000"),
      tunables("GLIBC_TUNABLES", "");
  test::ServerProcess server(test::make_temp_dir("settings"));
  ASSERT_TRUE(server.running()) << server.log();
  const auto vars = environment_of(server.pid());
  EXPECT_EQ(vars.count("OMP_WAIT_POLICY"), 0u) << "GOMP_SPINCOUNT is the user's choice of waiting";
  EXPECT_EQ(vars.at("GOMP_SPINCOUNT"), "10000");
  EXPECT_EQ(vars.at("GLIBC_TUNABLES"), "");
}

}  // namespace
}  // namespace md
