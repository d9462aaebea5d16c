// Status and StatusOr: how every function that faces untrusted input reports failure
// (modelled on Draco's core/status.h). No exceptions cross the core's public API.
#pragma once

#include <cassert>
#include <optional>
#include <string>
#include <utility>

namespace md {

// Error classes; each maps to one HTTP status in the server (see server/problem.cpp).
enum class StatusCode {
  kOk = 0,
  kInvalidInput,       // malformed file or mesh: truncated, lying lengths, bad indices (400)
  kUnsupported,        // valid but unsupported: format, required glTF extension (415)
  kUnprocessable,      // valid file, nothing to denoise or parameter out of range (422)
  kLimitExceeded,      // declared sizes exceed the configured limits (413)
  kCancelled,          // the caller's cancellation flag was raised
  kUnavailable,        // try again later: a full queue, shutting down, storage not writable (503)
  kResourceExhausted,  // no space left to store it, or out of memory (507)
  kNotFound,           // no such job, or no longer the caller's to update (404)
  kInternal,           // a bug on our side (500)
};

class Status {
 public:
  Status() = default;
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}
  static Status Ok() { return {}; }

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

inline Status InvalidInput(std::string m) { return {StatusCode::kInvalidInput, std::move(m)}; }
inline Status Unsupported(std::string m) { return {StatusCode::kUnsupported, std::move(m)}; }
inline Status Unprocessable(std::string m) { return {StatusCode::kUnprocessable, std::move(m)}; }
inline Status LimitExceeded(std::string m) { return {StatusCode::kLimitExceeded, std::move(m)}; }
inline Status Unavailable(std::string m) { return {StatusCode::kUnavailable, std::move(m)}; }
inline Status ResourceExhausted(std::string m) { return {StatusCode::kResourceExhausted, std::move(m)}; }
inline Status NotFound(std::string m) { return {StatusCode::kNotFound, std::move(m)}; }
// The caller asked the work to stop (RunControl::cancel): every cancelled method returns this.
inline Status Cancelled() { return {StatusCode::kCancelled, "cancelled"}; }

// A value or the Status that explains why there is none.
template <typename T>
class StatusOr {
 public:
  StatusOr(Status status) : status_(std::move(status)) { assert(!status_.ok()); }
  StatusOr(T value) : value_(std::move(value)) {}

  bool ok() const { return status_.ok(); }
  const Status& status() const { return status_; }
  T& value() & { return *value_; }
  const T& value() const& { return *value_; }
  T&& value() && { return std::move(*value_); }

 private:
  Status status_;
  std::optional<T> value_;
};

}  // namespace md

#define MD_RETURN_IF_ERROR(expr)             \
  do {                                       \
    ::md::Status md_status_ = (expr);        \
    if (!md_status_.ok()) return md_status_; \
  } while (0)

#define MD_CONCAT_INNER(a, b) a##b
#define MD_CONCAT(a, b) MD_CONCAT_INNER(a, b)
#define MD_ASSIGN_OR_RETURN(lhs, expr) MD_ASSIGN_OR_RETURN_IMPL(MD_CONCAT(md_sor_, __LINE__), lhs, expr)
#define MD_ASSIGN_OR_RETURN_IMPL(tmp, lhs, expr) \
  auto tmp = (expr);                             \
  if (!tmp.ok()) return tmp.status();            \
  lhs = std::move(tmp).value()
