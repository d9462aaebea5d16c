#include "api.h"

#include <algorithm>
#include <thread>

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

ApiResponse json_response(int status, const nlohmann::json& j) {
  ApiResponse r;
  r.status = status;
  r.body = to_wire(j);
  return r;
}

ApiResponse job_response(const JobRecord& job, int status) { return json_response(status, job_to_json(job)); }

namespace {

bool constant_time_equal(const std::string& a, const std::string& b) {
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  const std::string& other = a.size() == b.size() ? b : a;  // compare a with itself on length mismatch
  for (std::size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ other[i]);
  return diff == 0;
}

}  // namespace

std::string ApiRequest::header(const std::string& lower_name) const {
  auto it = headers.find(lower_name);
  return it == headers.end() ? std::string() : it->second;
}

Api::Api(const ServerConfig& server_config, JobStore& job_store, JobRunner& job_runner, JobEvents& job_events,
         Metrics& server_metrics, PreviewRenderer& preview_renderer)
    : config(server_config),
      store(job_store),
      runner(job_runner),
      events(job_events),
      metrics(server_metrics),
      previews(preview_renderer) {}

bool Api::authorized(const ApiRequest& r) const {
  if (config.api_key.empty()) return true;
  std::string presented = r.header("x-api-key");
  const std::string auth = r.header("authorization");
  if (presented.empty() && auth.rfind("Bearer ", 0) == 0) presented = auth.substr(7);
  return !presented.empty() && constant_time_equal(presented, config.api_key);
}

namespace {

// An Idempotency-Key as RFC 9110 allows a header value, bounded: 1 to 255 visible ASCII characters.
md::Status check_idempotency_key(const std::string& key) {
  const bool visible = std::all_of(key.begin(), key.end(), [](char c) { return c > 0x20 && c < 0x7F; });
  if (!key.empty() && key.size() <= 255 && visible) return md::Status::Ok();
  return md::InvalidInput("Idempotency-Key must be 1 to 255 visible ASCII characters");
}

}  // namespace

md::Status Api::same_request(const JobRecord& first, const JobParams& params, md::MeshFormat format,
                             const std::string& body) {
  const std::string differs =
      "Idempotency-Key was used for a different request (job " + first.id + "); use a new key for a new job";
  if (first.input_format != format || first.params.to_json() != params.to_json() ||
      first.input_bytes != body.size())
    return md::Unprocessable(differs);
  MD_ASSIGN_OR_RETURN(const std::string stored, store.read_input(first.id));
  return stored == body ? md::Status::Ok() : md::Unprocessable(differs);
}

md::StatusOr<JobStore::Created> Api::accept_upload(const ApiRequest& r, std::size_t max_vertices,
                                                   const std::optional<std::string>& idempotency_key) {
  if (r.multipart && r.body.empty() && r.filename.empty())
    return md::InvalidInput("the multipart body has no 'file' part; send curl -F file=@scan.glb");
  if (idempotency_key) MD_RETURN_IF_ERROR(check_idempotency_key(*idempotency_key));
  const std::string key = idempotency_key.value_or("");
  const auto format = upload_format(r);
  if (!format)
    return md::Unsupported("unsupported content type '" + r.body_type.substr(0, 80) +
                           "': send model/gltf-binary, model/gltf+json or application/x-draco, or name the "
                           "format with ?format=" +
                           md::format_names(false, "|"));
  MD_ASSIGN_OR_RETURN(JobParams params, parse_params(r.fields, *format));
  params.max_vertices = max_vertices;
  // A retried request gets its job, however full the queue is now.
  if (!key.empty()) {
    MD_ASSIGN_OR_RETURN(const std::optional<JobRecord> first, store.find_by_key(key));
    if (first) {
      MD_RETURN_IF_ERROR(same_request(*first, params, *format, r.body));
      return JobStore::Created{*first, true};
    }
  }
  if (runner.draining()) return md::Unavailable("the server is shutting down; retry on another instance");
  // Only the first bytes are looked at here: reading the mesh is the worker's.
  MD_RETURN_IF_ERROR(md::format_spec(*format).check_signature(r.body));
  MD_ASSIGN_OR_RETURN(JobStore::Created created,
                      store.create({params, *format, r.body, key, config.queue_size}));
  if (created.existed)  // the same key raced in from another request
    MD_RETURN_IF_ERROR(same_request(created.job, params, *format, r.body));
  metrics.upload_bytes.observe(static_cast<double>(r.body.size()));
  return created;
}

md::StatusOr<JobRecord> Api::find_job(const ApiRequest& r) {
  auto job = store.get(r.id);
  if (!job.ok() && job.status().code() == md::StatusCode::kNotFound)
    return md::NotFound("no job " + r.id.substr(0, 64));
  return job;
}

ApiResponse Api::result_response(const JobRecord& job, const ApiRequest& r) {
  if (job.state != JobState::kSucceeded)
    return problem_response(make_problem(409, std::string("the job is ") + state_name(job.state) +
                                                  "; the result is available once it has succeeded"),
                            r.path);
  auto source = store.open_result(job.id);
  if (!source.ok()) return status_response(source.status(), r.path);
  ApiResponse res;
  res.source = std::move(source).value();
  res.content_type = md::content_type(job.params.output);
  res.headers.emplace_back("Content-Disposition", "attachment; filename=\"" + job.id + "_denoised." +
                                                      md::format_name(job.params.output) + "\"");
  return res;
}

void Api::close_streams(std::chrono::steady_clock::time_point deadline) {
  closing = true;
  events.wake_all();
  while (sse_clients.load() > 0 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
}

}  // namespace mds
