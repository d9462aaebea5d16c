#include "log.h"

#include "problem.h"

#include <spdlog/sinks/stdout_sinks.h>

#include <atomic>
#include <cstdio>

namespace mds {

namespace {
std::atomic<bool> g_json{false};

// A text line shows a client's bytes with control bytes escaped: a decoded "%0a" in a path
// must not start a forged log line.
std::string printable(const std::string& text) {
  std::string out;
  for (unsigned char c : text) {
    if (c >= 0x20 && c != 0x7f && c != '\\') {
      out += static_cast<char>(c);
      continue;
    }
    char escaped[8];
    std::snprintf(escaped, sizeof escaped, "\\x%02x", c);
    out += escaped;
  }
  return out;
}

std::string message(const std::string& text) {
  return g_json ? "\"msg\":" + to_wire(nlohmann::json(text)) : printable(text);
}
}  // namespace

void setup_logging(bool json, const std::string& level) {
  g_json = json;
  spdlog::set_default_logger(spdlog::stderr_logger_mt("meshdenoise"));
  spdlog::set_level(spdlog::level::from_str(level));
  // In JSON mode every message is already a JSON member list ("msg":... or "http":{...}).
  spdlog::set_pattern(
      json ? R"({"time":"%Y-%m-%dT%H:%M:%S.%eZ","level":"%l",%v})" : "%Y-%m-%dT%H:%M:%S.%e %l %v",
      spdlog::pattern_time_type::utc);
}

bool json_logs() { return g_json; }

void log_info(const std::string& text) { spdlog::info("{}", message(text)); }
void log_error(const std::string& text) { spdlog::error("{}", message(text)); }
void log_warn(const std::string& text) { spdlog::warn("{}", message(text)); }

void log_request(const nlohmann::json& f) {
  if (g_json) {
    spdlog::info("\"http\":{}", to_wire(f));
    return;
  }
  spdlog::info("{} {} {} {} {}B {}", f.value("request_id", ""), printable(f.value("method", "")),
               printable(f.value("path", "")), f.value("status", 0), f.value("bytes", 0),
               f.value("remote", ""));
}

}  // namespace mds
