// RFC 9457 problem details: every error the API returns, with a message that says what to fix.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "util/status.h"

namespace mds {

struct Problem {
  int status = 500;
  std::string title;   // short, fixed per kind of problem
  std::string detail;  // what is wrong with this request and how to fix it
  std::string type = "about:blank";

  nlohmann::json to_json(const std::string& instance = "") const;
};

Problem make_problem(int status, std::string detail);
// HTTP status of a core Status: invalid input 400, unsupported 415, unprocessable 422, limit 413.
Problem problem_from_status(const md::Status& status);
Problem problem_from_json(const nlohmann::json& j);

// JSON text for the wire and the logs. Strings a client sent may hold any bytes; invalid UTF-8
// is replaced by U+FFFD instead of throwing (nlohmann's default), so no request can make a
// handler or a log line throw.
std::string to_wire(const nlohmann::json& j);

}  // namespace mds
