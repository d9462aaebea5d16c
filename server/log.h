// Logging through spdlog in two shapes: text lines, or one JSON object per line (--log-json).
// The shape is chosen once at start-up (set_json_logs), like spdlog's own default logger.
#pragma once

#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include <string>

namespace mds {

void setup_logging(bool json, const std::string& level);
bool json_logs();

// A message: text as is, or {"msg": text} in JSON mode.
void log_info(const std::string& text);
void log_warn(const std::string& text);
void log_error(const std::string& text);
// A request line: "id METHOD path status bytes remote", or {"http": {...}} in JSON mode.
void log_request(const nlohmann::json& fields);

}  // namespace mds
