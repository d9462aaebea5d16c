#include "job_record.h"

#include <algorithm>
#include <ctime>
#include <random>
#include <tuple>

namespace mds {

std::string iso8601(Clock::time_point t) {
  const std::time_t s = Clock::to_time_t(t);
  std::tm tm{};
  gmtime_r(&s, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

const char* state_name(JobState s) {
  switch (s) {
    case JobState::kQueued:
      return "queued";
    case JobState::kRunning:
      return "running";
    case JobState::kSucceeded:
      return "succeeded";
    case JobState::kFailed:
      return "failed";
    default:
      return "cancelled";
  }
}

std::optional<JobState> state_from_name(const std::string& n) {
  for (JobState s :
       {JobState::kQueued, JobState::kRunning, JobState::kSucceeded, JobState::kFailed, JobState::kCancelled})
    if (n == state_name(s)) return s;
  return std::nullopt;
}

nlohmann::json statistics_to_json(const md::DocumentSummary& s, double queued_seconds, double run_seconds) {
  return {
      {"vertices", s.vertices},
      {"welded_vertices", s.welded_vertices},
      {"faces", s.faces},
      {"parts", s.parts},
      {"surface", s.surface},
      {"crease", s.crease},
      {"corner", s.corner},
      {"iterations", s.iterations},
      {"mean_displacement", s.mean_displacement},
      {"degenerate_faces", s.report.degenerate_faces},
      {"boundary_edges", s.report.boundary_edges},
      {"nonmanifold_edges", s.report.nonmanifold_edges},
      {"isolated_vertices", s.report.isolated_vertices},
      {"seconds", [&] {
         nlohmann::json seconds = {{"denoise", s.seconds}, {"queued", queued_seconds}, {"run", run_seconds}};
         for (const md::StageTime& stage : s.stages) seconds[stage.name] = stage.seconds;
         return seconds;
       }()}};
}

nlohmann::json job_to_json(const JobRecord& job) {
  const std::string self = "/v1/jobs/" + job.id;
  nlohmann::json j = {
      {"id", job.id},
      {"state", state_name(job.state)},
      {"progress", job.progress},
      {"stage", job.stage},
      {"iteration", job.iteration},
      {"iterations_total", job.total_iterations},
      {"queue_position", job.queue_position},
      {"attempts", job.attempts},
      {"created_at", iso8601(job.created)},
      {"parameters", job.params.to_json()},
      {"input", {{"format", md::format_name(job.input_format)}, {"bytes", job.input_bytes}}},
      {"links", {{"self", self}, {"events", self + "/events"}}},
  };
  if (job.started) j["started_at"] = iso8601(*job.started);
  if (job.finished) j["finished_at"] = iso8601(*job.finished);
  if (job.state == JobState::kRunning && !job.owner.empty()) j["replica"] = job.owner;
  if (job.state == JobState::kSucceeded) {
    j["links"]["result"] = self + "/result";
    j["result"] = {{"format", md::format_name(job.params.output)}, {"bytes", job.result_bytes}};
  }
  if (!job.statistics.is_null()) j["statistics"] = job.statistics;
  if (job.error) j["error"] = job.error->to_json(self);
  return j;
}

namespace {

int64_t to_ms(Clock::time_point t) {
  return std::chrono::duration_cast<std::chrono::milliseconds>(t.time_since_epoch()).count();
}
Clock::time_point from_ms(int64_t ms) { return Clock::time_point(std::chrono::milliseconds(ms)); }

}  // namespace

JobCursor cursor_of(const JobRecord& job) { return {to_ms(job.created), job.id}; }

bool listed_after(const JobCursor& job, const JobCursor& cursor) {
  return std::tie(job.created_ms, job.id) < std::tie(cursor.created_ms, cursor.id);
}

std::string cursor_token(const JobCursor& cursor) {
  return std::to_string(cursor.created_ms) + "." + cursor.id;
}

std::optional<JobCursor> cursor_from_token(const std::string& token) {
  const std::size_t dot = token.find('.');
  if (dot == 0 || dot > 18 || dot == std::string::npos) return std::nullopt;  // 18 digits fit int64_t
  JobCursor cursor{0, token.substr(dot + 1)};
  for (std::size_t i = 0; i < dot; ++i) {
    if (token[i] < '0' || token[i] > '9') return std::nullopt;
    cursor.created_ms = cursor.created_ms * 10 + (token[i] - '0');
  }
  if (!is_valid_job_id(cursor.id)) return std::nullopt;
  return cursor;
}

JobRecord new_job_record(const JobParams& params, md::MeshFormat input_format, std::size_t input_bytes,
                         const std::string& idempotency_key) {
  JobRecord job;
  job.id = random_job_id();
  job.params = params;
  job.input_format = input_format;
  job.input_bytes = input_bytes;
  job.created = Clock::now();
  job.idempotency_key = idempotency_key;
  if (auto it = params.method.values.find("iterations"); it != params.method.values.end())
    job.total_iterations = static_cast<int>(it->second);
  return job;
}

nlohmann::json record_to_json(const JobRecord& job) {
  nlohmann::json j = {{"id", job.id},
                      {"state", state_name(job.state)},
                      {"params", job.params.to_stored_json()},
                      {"input_format", md::format_name(job.input_format)},
                      {"input_bytes", job.input_bytes},
                      {"created_ms", to_ms(job.created)},
                      {"progress", job.progress},
                      {"stage", job.stage},
                      {"iteration", job.iteration},
                      {"total_iterations", job.total_iterations},
                      {"result_bytes", job.result_bytes},
                      {"statistics", job.statistics},
                      {"attempts", job.attempts},
                      {"version", job.version}};
  if (job.started) j["started_ms"] = to_ms(*job.started);
  if (job.finished) j["finished_ms"] = to_ms(*job.finished);
  if (job.error) j["error"] = job.error->to_json();
  if (!job.idempotency_key.empty()) j["idempotency_key"] = job.idempotency_key;
  if (!job.owner.empty()) j["owner"] = job.owner;
  if (job.cancel_requested) j["cancel_requested"] = true;
  return j;
}

std::optional<JobRecord> record_from_json(const nlohmann::json& j) {
  if (!j.is_object() || !is_valid_job_id(j.value("id", std::string()))) return std::nullopt;
  const auto params = JobParams::from_json(j.value("params", nlohmann::json()));
  const auto state = state_from_name(j.value("state", std::string()));
  const auto input_format = md::format_from_name(j.value("input_format", std::string()));
  if (!params || !state || !input_format) return std::nullopt;
  try {  // a field of the wrong type: not a record
    JobRecord job;
    job.id = j["id"];
    job.params = *params;
    job.state = *state;
    job.input_format = *input_format;
    job.input_bytes = j.value("input_bytes", std::size_t{0});
    job.created = from_ms(j.value("created_ms", int64_t{0}));
    job.progress = j.value("progress", 0.0);
    job.stage = j.value("stage", std::string("queued"));
    job.iteration = j.value("iteration", 0);
    job.total_iterations = j.value("total_iterations", 0);
    job.result_bytes = j.value("result_bytes", std::size_t{0});
    job.statistics = j.value("statistics", nlohmann::json());
    job.attempts = j.value("attempts", 0);
    job.version = j.value("version", uint64_t{0});
    if (j.contains("started_ms")) job.started = from_ms(j["started_ms"]);
    if (j.contains("finished_ms")) job.finished = from_ms(j["finished_ms"]);
    if (j.contains("error")) job.error = problem_from_json(j["error"]);
    job.idempotency_key = j.value("idempotency_key", std::string());
    job.owner = j.value("owner", std::string());
    job.cancel_requested = j.value("cancel_requested", false);
    return job;
  } catch (const nlohmann::json::exception&) {
    return std::nullopt;
  }
}

std::string random_job_id() {
  std::random_device device;  // the OS source (/dev/urandom), not a seeded PRNG
  std::string id;
  static const char* kHex = "0123456789abcdef";
  for (int word = 0; word < 4; ++word) {
    uint32_t bits = device();
    for (int k = 0; k < 8; ++k, bits >>= 4) id += kHex[bits & 0xF];
  }
  return id;
}

bool is_valid_job_id(const std::string& id) {
  return id.size() == 32 && std::all_of(id.begin(), id.end(), [](char c) {
           return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f');
         });
}

}  // namespace mds
