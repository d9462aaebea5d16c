#include "api.h"

#include <thread>

#include "table_json.h"

namespace mds {

ApiResponse status_response(const md::Status& s, const std::string& instance) {
  ApiResponse r = problem_response(problem_from_status(s), instance);
  if (s.code() == md::StatusCode::kUnavailable) r.headers.emplace_back("Retry-After", "5");
  return r;
}

ApiResponse problem_response(const Problem& p, const std::string& instance) {
  ApiResponse r;
  r.status = p.status;
  r.body = to_wire(p.to_json(instance));
  r.content_type = "application/problem+json";
  return r;
}

std::optional<md::MeshFormat> upload_format(const ApiRequest& r) {
  if (auto it = r.fields.find("format"); it != r.fields.end()) return md::format_from_name(it->second);
  if (auto f = md::format_from_content_type(r.body_type)) return f;
  if (!r.filename.empty()) {
    if (auto f = md::format_from_extension(r.filename)) return f;
  }
  const std::string type = r.body_type.substr(0, r.body_type.find(';'));
  if (type.empty() || type == "application/octet-stream") {  // formats with a magic number say what they are
    for (md::MeshFormat f : md::all_formats())
      if (f.spec().identified_by_magic && f.spec().check_signature(r.body).ok()) return f;
  }
  return std::nullopt;
}

namespace {

const char* kVersion = "0.1.0";

ApiResponse json_response(int status, const nlohmann::json& j) {
  ApiResponse r;
  r.status = status;
  r.body = to_wire(j);
  return r;
}

bool constant_time_equal(const std::string& a, const std::string& b) {
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  const std::string& other = a.size() == b.size() ? b : a;  // compare a with itself on length mismatch
  for (std::size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ other[i]);
  return diff == 0;
}

std::string sse_event(const char* event, uint64_t id, const nlohmann::json& data) {
  return std::string("event: ") + event + "\nid: " + std::to_string(id) + "\ndata: " + to_wire(data) + "\n\n";
}

JobState state_of(const Job& job) {
  std::lock_guard<std::mutex> lock(job.mutex);
  return job.state;
}

uint64_t version_of(const Job& job) {
  std::lock_guard<std::mutex> lock(job.mutex);
  return job.version;
}

ApiResponse no_such_job(const ApiRequest& r) {
  return problem_response(make_problem(404, "no job " + r.id.substr(0, 64)), r.path);
}

}  // namespace

std::string ApiRequest::header(const std::string& lower_name) const {
  auto it = headers.find(lower_name);
  return it == headers.end() ? std::string() : it->second;
}

Api::Api(const ServerConfig& config, JobStore& store, JobQueue& queue, Metrics& metrics)
    : config_(config), store_(store), queue_(queue), metrics_(metrics) {}

bool Api::authorized(const ApiRequest& r) const {
  if (config_.api_key.empty()) return true;
  std::string presented = r.header("x-api-key");
  const std::string auth = r.header("authorization");
  if (presented.empty() && auth.rfind("Bearer ", 0) == 0) presented = auth.substr(7);
  return !presented.empty() && constant_time_equal(presented, config_.api_key);
}

md::StatusOr<std::shared_ptr<Job>> Api::accept_upload(const ApiRequest& r, std::size_t max_vertices) {
  if (queue_.draining()) return md::Unavailable("the server is shutting down; retry on another instance");
  if (r.multipart && r.body.empty() && r.filename.empty())
    return md::InvalidInput("the multipart body has no 'file' part; send curl -F file=@scan.glb");
  const auto format = upload_format(r);
  if (!format)
    return md::Unsupported("unsupported content type '" + r.body_type.substr(0, 80) +
                           "': send model/gltf-binary, model/gltf+json or application/x-draco, or name the "
                           "format with ?format=" +
                           md::format_names(false, "|"));
  MD_ASSIGN_OR_RETURN(JobParams params, parse_params(r.fields, *format));
  params.max_vertices = max_vertices;
  if (queue_.full()) return md::Unavailable("the job queue is full; retry later");
  // Only the first bytes are looked at here: reading the mesh is the worker's.
  MD_RETURN_IF_ERROR(md::format_spec(*format).check_signature(r.body));
  auto created = store_.create(params, *format, r.body);
  if (!created.ok())
    return md::Status(created.status().code(), "cannot store the upload: " + created.status().message());
  std::shared_ptr<Job> job = std::move(created).value();
  if (!queue_.submit(job)) {
    store_.remove(job->id);
    return md::Unavailable("the job queue is full; retry later");
  }
  metrics_.upload_bytes.observe(static_cast<double>(r.body.size()));
  return job;
}

ApiResponse Api::job_response(const Job& job, int status) {
  return json_response(status, job_to_json(job, queue_.position(job)));
}

ApiResponse Api::submit_job(const ApiRequest& r) {
  auto accepted = accept_upload(r, config_.max_vertices);
  if (!accepted.ok()) return status_response(accepted.status());
  const Job& job = *accepted.value();
  ApiResponse res = job_response(job, 202);
  res.headers.emplace_back("Location", "/v1/jobs/" + job.id);
  return res;
}

ApiResponse Api::get_job(const ApiRequest& r) {
  auto job = store_.find(r.id);
  if (!job) return no_such_job(r);
  return job_response(*job, 200);
}

ApiResponse Api::job_events(const ApiRequest& r) {
  auto job = store_.find(r.id);
  if (!job) return no_such_job(r);
  if (sse_clients_.fetch_add(1) >= config_.max_sse_clients) {
    --sse_clients_;
    return status_response(md::Unavailable("too many event streams; poll GET /v1/jobs/{id} instead"));
  }
  ApiResponse res;
  res.content_type = "text/event-stream";
  res.headers.emplace_back("Cache-Control", "no-store");
  // Counted from the check above until the stream's last copy is gone.
  res.stream = [this, job, counted = std::shared_ptr<void>(nullptr, [this](void*) { --sse_clients_; })](
                   const StreamWriter& write) {
    uint64_t seen = ~uint64_t{0};
    auto last_write = std::chrono::steady_clock::now() - std::chrono::seconds(1);
    for (;;) {
      if (closing_) {
        write(
            sse_event("shutdown", seen == ~uint64_t{0} ? 0 : seen, job_to_json(*job, queue_.position(*job))));
        break;
      }
      // Short waits, so that a shutdown is seen within a quarter second.
      const uint64_t version = queue_.wait_for_change(*job, seen, std::chrono::milliseconds(250));
      if (version == seen) {  // nothing new: every 15 s a comment keeps proxies from closing the stream
        if (std::chrono::steady_clock::now() - last_write < std::chrono::seconds(15)) continue;
        if (!write(": keep-alive\n\n")) break;
        last_write = std::chrono::steady_clock::now();
        continue;
      }
      // At most ten events a second: a client far away (or slow to read) is not sent one per
      // iteration; each event carries the job as it is when sent.
      const auto since = std::chrono::steady_clock::now() - last_write;
      if (since < std::chrono::milliseconds(100))
        std::this_thread::sleep_for(std::chrono::milliseconds(100) - since);
      seen = version_of(*job);
      last_write = std::chrono::steady_clock::now();
      const nlohmann::json body = job_to_json(*job, queue_.position(*job));
      const JobState state = state_of(*job);
      if (!write(sse_event(is_terminal(state) ? state_name(state) : "progress", seen, body)) ||
          is_terminal(state))
        break;
    }
  };
  return res;
}

ApiResponse Api::job_result(const ApiRequest& r) {
  auto job = store_.find(r.id);
  if (!job) return no_such_job(r);
  const JobState state = state_of(*job);
  if (state != JobState::kSucceeded)
    return problem_response(make_problem(409, std::string("the job is ") + state_name(state) +
                                                  "; the result is available once it has succeeded"),
                            r.path);
  ApiResponse res;
  res.source = store_.open_result(*job);
  if (!res.source)
    return problem_response(make_problem(404, "the result has expired or was deleted"), r.path);
  res.content_type = md::content_type(job->params.output);
  res.headers.emplace_back("Content-Disposition", "attachment; filename=\"" + job->id + "_denoised." +
                                                      md::format_name(job->params.output) + "\"");
  return res;
}

ApiResponse Api::delete_job(const ApiRequest& r) {
  auto job = store_.find(r.id);
  if (!job) return no_such_job(r);
  if (!is_terminal(state_of(*job))) {
    queue_.cancel(job);  // a running job stops within one iteration; the resource stays readable
    return job_response(*job, 202);
  }
  store_.remove(job->id);
  ApiResponse res;
  res.status = 204;
  res.content_type.clear();
  return res;
}

ApiResponse Api::denoise_sync(const ApiRequest& r) {
  const std::size_t limit = std::min(config_.max_vertices, config_.sync_max_vertices);
  auto accepted = accept_upload(r, limit);
  if (!accepted.ok()) return status_response(accepted.status());
  const std::shared_ptr<Job>& job = accepted.value();
  if (std::optional<ApiResponse> abandoned = wait_for_sync_job(r, job)) {
    store_.remove(job->id);
    return *abandoned;
  }
  ApiRequest result_request = r;
  result_request.id = job->id;
  ApiResponse res = job_result(result_request);
  {
    std::lock_guard<std::mutex> lock(job->mutex);
    if (res.status != 200 && job->error) {
      res = problem_response(*job->error);
      if (job->error->status == 413)
        res.body =
            to_wire(make_problem(413, job->error->detail + "; POST /v1/denoise takes meshes up to " +
                                          std::to_string(limit) + " vertices" +
                                          (limit < config_.max_vertices ? ", POST /v1/jobs larger ones" : ""))
                        .to_json());
    }
    if (job->state == JobState::kCancelled)
      res = problem_response(make_problem(503, "the job was cancelled"));
  }
  store_.remove(job->id);
  return res;
}

// Waits for a POST /v1/denoise job to end. Cancels it, with the answer to give, when its client
// has gone (nobody would read the result) or when the server shuts down before it started.
std::optional<ApiResponse> Api::wait_for_sync_job(const ApiRequest& r, const std::shared_ptr<Job>& job) {
  uint64_t seen = ~uint64_t{0};
  for (;;) {
    seen = queue_.wait_for_change(*job, seen, std::chrono::milliseconds(250));
    const JobState state = state_of(*job);
    if (is_terminal(state)) return std::nullopt;
    if (r.client_gone && r.client_gone()) {
      queue_.cancel(job);
      return problem_response(make_problem(499, "the client closed the connection"));
    }
    if (queue_.draining() && state == JobState::kQueued) {
      queue_.cancel(job);
      return status_response(md::Unavailable("the server is shutting down; retry on another instance"));
    }
  }
}

void Api::close_streams(std::chrono::steady_clock::time_point deadline) {
  closing_ = true;
  queue_.notify_change();
  while (sse_clients_.load() > 0 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
}

ApiResponse Api::info(const ApiRequest&) {
  return json_response(200, {{"name", "meshdenoise"},
                             {"version", kVersion},
                             {"methods", methods_info_json()},
                             {"input_formats", format_list(false)},
                             {"output_formats", format_list(true)},
                             {"limits",
                              {{"max_upload_bytes", config_.max_upload_bytes},
                               {"max_vertices", config_.max_vertices},
                               {"sync_max_vertices", config_.sync_max_vertices},
                               {"queue_size", config_.queue_size},
                               {"workers", config_.workers},
                               {"retention_seconds", config_.retention_seconds}}},
                             {"auth", config_.api_key.empty() ? "none" : "api-key"}});
}

ApiResponse Api::healthz(const ApiRequest&) { return json_response(200, {{"status", "ok"}}); }

ApiResponse Api::readyz(const ApiRequest&) {
  if (queue_.draining()) return json_response(503, {{"status", "draining"}});
  if (queue_.full()) return json_response(503, {{"status", "queue full"}});
  if (!store_.writable()) return json_response(503, {{"status", "store not writable"}});
  return json_response(200, {{"status", "ready"}});
}

ApiResponse Api::metrics(const ApiRequest&) {
  std::map<std::string, double> gauges;
  const auto counts = store_.count_by_state();
  for (JobState s : {JobState::kQueued, JobState::kRunning, JobState::kSucceeded, JobState::kFailed,
                     JobState::kCancelled}) {
    auto it = counts.find(s);
    gauges[std::string("meshdenoise_jobs{state=\"") + state_name(s) + "\"}"] =
        it == counts.end() ? 0.0 : double(it->second);
  }
  gauges["meshdenoise_queue_depth"] = static_cast<double>(queue_.depth());
  gauges["meshdenoise_queue_capacity"] = static_cast<double>(config_.queue_size);
  gauges["meshdenoise_sse_clients"] = static_cast<double>(sse_clients_.load());
  ApiResponse res;
  res.content_type = "text/plain; version=0.0.4";
  res.body = metrics_.render(gauges);
  return res;
}

}  // namespace mds
