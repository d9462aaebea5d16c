// The programs set for themselves what the C library and OpenMP read only at start
// (util/process_settings.h): the real server's environment, read from /proc while it runs.
#include "helpers.h"
#include "server_process.h"
#include "util/process_settings.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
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
  // glibc 2.36 applies every tunable of the variable but writes back into the environment, and
  // so into /proc/PID/environ, only the first (`ld.so --list-tunables` shows both set).
  const std::string tunables_seen = vars.count("GLIBC_TUNABLES") ? vars.at("GLIBC_TUNABLES") : "";
  EXPECT_EQ(tunables_seen.rfind("glibc.malloc.hugetlb=1", 0), 0u) << tunables_seen;
}

// Every tunable of the setting is one glibc knows and takes (a misspelt name is silently
// ignored): the dynamic loader lists the values in effect under that GLIBC_TUNABLES.
TEST(ProcessSettings, GlibcTakesEveryTunableSet) {
  const char* loader = "/lib64/ld-linux-x86-64.so.2";
  if (!std::filesystem::exists(loader)) GTEST_SKIP() << "no " << loader << " on this architecture";
  const ProcessSetting& tunables = kProcessSettings[0];
  ASSERT_STREQ(tunables.name, "GLIBC_TUNABLES");
  const std::string command =
      std::string("GLIBC_TUNABLES='") + tunables.value + "' " + loader + " --list-tunables";
  std::string listed;
  if (FILE* pipe = ::popen(command.c_str(), "r")) {
    char buffer[4096];
    for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;) listed.append(buffer, n);
    ::pclose(pipe);
  }
  std::istringstream list(tunables.value);
  int checked = 0;
  for (std::string entry; std::getline(list, entry, ':'); ++checked) {
    const auto eq = entry.find('=');
    ASSERT_NE(eq, std::string::npos) << entry;
    char expected[128];
    std::snprintf(expected, sizeof expected, "%s: 0x%lx ", entry.substr(0, eq).c_str(),
                  std::stoul(entry.substr(eq + 1)));
    EXPECT_NE(listed.find(expected), std::string::npos) << expected << "not in:\n" << listed;
  }
  EXPECT_EQ(checked, 2);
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
