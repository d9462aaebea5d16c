// A job as the service knows it: a plain snapshot (JobRecord) that the stores hand out and take
// back, its one codec (what a store keeps), and the API's view of it. No locks, no paths: the
// store that holds the job decides how it is kept and shared.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "job_params.h"
#include "pipeline/denoise_document.h"
#include "problem.h"

namespace mds {

enum class JobState { kQueued, kRunning, kSucceeded, kFailed, kCancelled };
const char* state_name(JobState s);
std::optional<JobState> state_from_name(const std::string& name);
inline bool is_terminal(JobState s) {
  return s == JobState::kSucceeded || s == JobState::kFailed || s == JobState::kCancelled;
}

using Clock = std::chrono::system_clock;
std::string iso8601(Clock::time_point t);

struct JobRecord {
  // Fixed at creation.
  std::string id;  // 32 lowercase hex digits (128 random bits)
  JobParams params;
  md::MeshFormat input_format = md::MeshFormat::kGlb;
  std::size_t input_bytes = 0;
  Clock::time_point created;
  std::string idempotency_key;  // the client's Idempotency-Key, if it sent one

  // Changed by the worker that runs it and by cancellation.
  JobState state = JobState::kQueued;
  double progress = 0.0;  // 0..1, never decreases within an attempt
  std::string stage = "queued";
  int iteration = 0, total_iterations = 0;
  std::optional<Clock::time_point> started, finished;
  nlohmann::json statistics;  // null until the job has run (statistics_to_json)
  std::optional<Problem> error;
  std::size_t result_bytes = 0;
  int attempts = 0;               // times a worker has taken it (a lost worker's job is run again)
  std::string owner;              // the replica running it (while running)
  bool cancel_requested = false;  // DELETE while running: the runner stops at its next check
  uint64_t version = 0;           // bumped by the store on every change (event ids)

  int queue_position = -1;  // 0-based place among queued jobs when read; -1 when not queued
};

// A queued record for a new upload, with a fresh id.
JobRecord new_job_record(const JobParams& params, md::MeshFormat input_format, std::size_t input_bytes,
                         const std::string& idempotency_key);

// What a store keeps of a record (all but queue_position), and the record back; none when the
// text is not one (a store skips it).
nlohmann::json record_to_json(const JobRecord& job);
std::optional<JobRecord> record_from_json(const nlohmann::json& j);

// The statistics block of a finished job: counts, classes, seconds per stage.
nlohmann::json statistics_to_json(const md::DocumentSummary& s, double queued_seconds, double run_seconds);

// The job resource of the API (GET /v1/jobs/{id}).
nlohmann::json job_to_json(const JobRecord& job);

// Where a listing of jobs stands: they are listed newest first, by creation time (to the
// millisecond) and then by id, so that a job keeps its place between pages.
struct JobCursor {
  int64_t created_ms = 0;
  std::string id;
};
JobCursor cursor_of(const JobRecord& job);
bool listed_after(const JobCursor& job, const JobCursor& cursor);  // `job` comes after `cursor`
// The page_token of the API ("<created_ms>.<id>"), and back; none for text that is not one.
std::string cursor_token(const JobCursor& cursor);
std::optional<JobCursor> cursor_from_token(const std::string& token);

// 32 lowercase hex digits from 128 bits of the OS random source.
std::string random_job_id();
bool is_valid_job_id(const std::string& id);

}  // namespace mds
