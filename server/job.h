// A denoising job as the service knows it: its parameters, its state and progress, and what it
// produced. Shared between the store (which owns it), the workers and the HTTP handlers.
#pragma once

#include <atomic>
#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "denoise/method_registry.h"
#include "io/mesh_io.h"
#include "pipeline/denoise_document.h"
#include "problem.h"

namespace mds {

enum class JobState { kQueued, kRunning, kSucceeded, kFailed, kCancelled };
const char* state_name(JobState s);
std::optional<JobState> state_from_name(const std::string& name);
inline bool is_terminal(JobState s) {
  return s == JobState::kSucceeded || s == JobState::kFailed || s == JobState::kCancelled;
}

// What the caller asked for. Parsed and range-checked from query or form fields.
struct JobParams {
  md::MethodRequest method;                      // resolved: every parameter of the method has its value
  md::MeshFormat output = md::MeshFormat::kGlb;  // default: the input's format
  bool draco = false;                            // compress glTF output (KHR_draco_mesh_compression)
  std::size_t max_vertices = 0;  // this job's limit (POST /v1/denoise has its own); 0: the server's

  JobParams();                     // the default method at its defaults
  nlohmann::json to_json() const;  // the API's view: method, output, draco and every parameter's value
  static std::optional<JobParams> from_json(const nlohmann::json& j);
};

// Parses `fields` (query and form parameters) for an input of `input_format`: `method`,
// `output`, `draco`, and any parameter of the method by its name in the method table. Unknown
// fields and values out of range are kUnprocessable (422), a field given twice kInvalidInput
// (400), each naming the field.
md::StatusOr<JobParams> parse_params(const std::multimap<std::string, std::string>& fields,
                                     md::MeshFormat input_format);

using Clock = std::chrono::system_clock;
std::string iso8601(Clock::time_point t);

struct Job {
  // Fixed at creation.
  std::string id;  // 32 lowercase hex digits (128 random bits)
  JobParams params;
  md::MeshFormat input_format = md::MeshFormat::kGlb;
  std::size_t input_bytes = 0;
  Clock::time_point created;
  std::string idempotency_key;  // the client's Idempotency-Key, if it sent one
  std::atomic<bool> cancel{false};

  // Changed by the worker and the store; read under `mutex`.
  mutable std::mutex mutex;
  JobState state = JobState::kQueued;
  double progress = 0.0;  // 0..1, never decreases
  std::string stage = "queued";
  int iteration = 0, total_iterations = 0;
  std::optional<Clock::time_point> started, finished;
  nlohmann::json statistics;  // null until the job has run (statistics_to_json)
  std::optional<Problem> error;
  std::size_t result_bytes = 0;
  uint64_t version = 0;  // bumped on every change (SSE waits on it)

  // The store's: serialises writing this job's files with removing them, so that a record
  // saved by the worker can never come back after a DELETE has answered 204.
  mutable std::mutex io_mutex;
  bool deleted = false;  // under io_mutex
};

// The statistics block of a finished job: counts, classes, seconds per stage.
nlohmann::json statistics_to_json(const md::DocumentSummary& s, double queued_seconds, double run_seconds);

// The job resource of the API (GET /v1/jobs/{id}); queue_position is -1 when not queued.
nlohmann::json job_to_json(const Job& job, int queue_position);

}  // namespace mds
