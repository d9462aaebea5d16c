#include "problem.h"

namespace mds {

namespace {

const char* title_for(int status) {
  switch (status) {
    case 400:
      return "Malformed mesh or request";
    case 401:
      return "Missing or wrong API key";
    case 404:
      return "Not found";
    case 405:
      return "Method not allowed";
    case 408:
      return "Request timeout";
    case 409:
      return "Not finished";
    case 411:
      return "Length required";
    case 413:
      return "Content too large";
    case 414:
      return "URI too long";
    case 415:
      return "Unsupported media type";
    case 422:
      return "Unprocessable content";
    case 429:
      return "Too many requests";
    case 431:
      return "Request header fields too large";
    case 499:
      return "Cancelled";
    case 500:
      return "Internal error";
    case 501:
      return "Not implemented";
    case 503:
      return "Service unavailable";
    case 505:
      return "HTTP version not supported";
    case 507:
      return "Insufficient storage";
    default:
      return status >= 500 ? "Server error" : "Bad request";
  }
}

}  // namespace

nlohmann::json Problem::to_json(const std::string& instance) const {
  nlohmann::json j = {{"type", type}, {"title", title}, {"status", status}, {"detail", detail}};
  if (!instance.empty()) j["instance"] = instance;
  return j;
}

Problem make_problem(int status, std::string detail) {
  Problem p;
  p.status = status;
  p.title = title_for(status);
  p.detail = std::move(detail);
  return p;
}

Problem problem_from_status(const md::Status& s) {
  switch (s.code()) {
    case md::StatusCode::kInvalidInput:
      return make_problem(400, s.message());
    case md::StatusCode::kUnsupported:
      return make_problem(415, s.message());
    case md::StatusCode::kUnprocessable:
      return make_problem(422, s.message());
    case md::StatusCode::kLimitExceeded:
      return make_problem(413, s.message());
    case md::StatusCode::kCancelled:
      return make_problem(499, "the job was cancelled");
    case md::StatusCode::kUnavailable:
      return make_problem(503, s.message());
    case md::StatusCode::kResourceExhausted:
      return make_problem(507, s.message());
    case md::StatusCode::kNotFound:
      return make_problem(404, s.message());
    default:
      return make_problem(500, s.message());
  }
}

std::string to_wire(const nlohmann::json& j) {
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

Problem problem_from_json(const nlohmann::json& j) {
  Problem p = make_problem(j.value("status", 500), j.value("detail", std::string()));
  p.title = j.value("title", p.title);
  p.type = j.value("type", p.type);
  return p;
}

}  // namespace mds
