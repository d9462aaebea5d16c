// What the endpoints (server/routes/) share: plain request/response structs, the shared state,
// and the answers several of them give. No HTTP library here (http_server.cpp adapts).
#pragma once

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "config.h"
#include "job_events.h"
#include "job_runner.h"
#include "job_store.h"
#include "metrics.h"
#include "preview_renderer.h"

namespace mds {

struct ApiRequest {
  std::string path;                                // without the query
  std::string id;                                  // {id} of /v1/jobs/{id}/...
  std::multimap<std::string, std::string> fields;  // query parameters and multipart form fields
  std::map<std::string, std::string> headers;      // lower-case names
  std::string body;                                // the mesh: raw body or the multipart "file" part
  std::string body_type;                           // its content type
  std::string filename;                            // multipart file name, if any
  bool multipart = false;
  std::function<bool()> client_gone;  // true once the client has closed (may be empty)

  std::string header(const std::string& lower_name) const;
};

// Writes one chunk of a streamed response; false when the client has gone.
using StreamWriter = std::function<bool(const std::string&)>;

struct ApiResponse {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
  std::vector<std::pair<std::string, std::string>> headers;
  std::function<void(const StreamWriter&)> stream;  // set for Server-Sent Events
  std::shared_ptr<const ByteSource> source;         // set for a result sent from the store in pieces
};

// The one place a Status becomes an answer: problem_from_status's HTTP status, with Retry-After
// for kUnavailable (the client should try again).
ApiResponse status_response(const md::Status& s, const std::string& instance = "");
ApiResponse problem_response(const Problem& p, const std::string& instance = "");

// The upload's format: ?format= (or form field), else the content type, else the file name,
// else the magic bytes of an application/octet-stream body. None when nothing names one.
std::optional<md::MeshFormat> upload_format(const ApiRequest& r);

// What every endpoint shares: the configuration, the store, the runner, the metrics, the
// event streams and the preview renderer. The endpoints themselves are one file each in server/routes/
// (route.h).
class Api {
 public:
  Api(const ServerConfig& server_config, JobStore& job_store, JobRunner& job_runner, JobEvents& job_events,
      Metrics& server_metrics, PreviewRenderer& preview_renderer);

  // With an API key configured: true when the request carries it (constant-time comparison).
  bool authorized(const ApiRequest& r) const;
  // The upload checked, stored and queued; a refusal's code says what the client gets. With an
  // idempotency key a job already has, that job (`existed`) when the request is the same, and
  // kUnprocessable when it is not.
  md::StatusOr<JobStore::Created> accept_upload(
      const ApiRequest& r, std::size_t max_vertices,
      const std::optional<std::string>& idempotency_key = std::nullopt);
  // Ok when `params`, `format` and `body` are those `first` was created with.
  md::Status same_request(const JobRecord& first, const JobParams& params, md::MeshFormat format,
                          const std::string& body);
  // The job {id} of the request: 404 for an unknown one, 503 when the store cannot be reached.
  md::StatusOr<JobRecord> find_job(const ApiRequest& r);
  ApiResponse result_response(const JobRecord& job, const ApiRequest& r);  // its result, or why there is none

  // Shutdown: every event stream sends a final "shutdown" event and ends; waits for them
  // until `deadline` (a client that does not read may keep its stream past it).
  void close_streams(std::chrono::steady_clock::time_point deadline);

  const ServerConfig& config;
  JobStore& store;
  JobRunner& runner;
  JobEvents& events;
  Metrics& metrics;
  PreviewRenderer& previews;
  std::atomic<std::size_t> sse_clients{0};  // open event streams
  std::atomic<bool> closing{false};         // close_streams() was called
};

ApiResponse json_response(int status, const nlohmann::json& j);
// The page's embedded file `name` (ui_assets.h), with its ETag; 304 when the request has it.
ApiResponse ui_asset_response(const std::string& name, const ApiRequest& r);
ApiResponse job_response(const JobRecord& job, int status);  // the job resource

}  // namespace mds
