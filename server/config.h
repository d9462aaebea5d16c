// Server configuration: flags, each with a MESHDENOISE_* environment variable of the same name
// (--max-upload-bytes <-> MESHDENOISE_MAX_UPLOAD_BYTES); a flag wins over the variable.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace mds {

struct ServerConfig {
  std::string host = "127.0.0.1";               // 0.0.0.0 in the container; see README before exposing
  int port = 8080;                              // 0 = any free port (printed at start)
  int workers = 2;                              // jobs that run at once
  int threads_per_job = 1;                      // core threads per job (0 = all cores)
  int http_threads = 64;                        // threads serving requests (idle connections hold none)
  std::size_t max_upload_bytes = 256u << 20;    // body limit, also for chunked and compressed bodies
  std::size_t max_vertices = 20'000'000;        // per upload
  std::size_t sync_max_vertices = 500'000;      // POST /v1/denoise is for small meshes
  std::size_t queue_size = 64;                  // queued jobs before 503 + Retry-After
  std::size_t max_sse_clients = 0;              // concurrent event streams; 0 = half the HTTP threads
  std::size_t max_connections = 512;            // open connections in all
  std::size_t max_connections_per_client = 64;  // per remote address (0 = no limit; behind a proxy, raise it)
  int header_timeout_seconds = 10;              // for a whole request head
  int idle_timeout_seconds = 5;                 // keep-alive wait for the next request
  int io_timeout_seconds = 30;                  // one read of a body or one write of an answer
  std::string data_dir = "data";                // job store folder (without --database-url)
  std::string database_url;                     // libpq URI of a shared PostgreSQL job store (a cluster)
  std::string replica_id;              // this replica's name in the store and /metrics (default: host-random)
  int lease_seconds = 15;              // a running job's lease (cluster): re-run when it runs out
  int max_attempts = 3;                // runs of a job cut off by a lost replica before it fails
  int retention_seconds = 24 * 3600;   // finished jobs are deleted after this
  int shutdown_grace_seconds = 30;     // SIGTERM: time running jobs get to finish
  std::string api_key;                 // when set, required on all but /healthz /readyz /metrics
  bool allow_unauthenticated = false;  // serve beyond loopback without a key (refused otherwise)
  bool log_json = false;               // one JSON object per log line
  std::string log_level = "info";
  bool print_routes = false;        // print every route and exit (for the API tests)
  bool print_table_schema = false;  // print proto/tables.schema.json as the method table makes it, and exit
};

// Parses flags and environment; on --help or an error prints to stdout/stderr and returns the
// exit code in `exit_code`.
std::optional<ServerConfig> parse_config(int argc, char** argv, int& exit_code);

// Threads kept for short requests (probes, polls, submissions): long-held ones (event streams,
// uploads, downloads, POST /v1/denoise waits) share the rest, so they can never take them all.
int reserved_http_threads(int http_threads);
bool is_loopback_host(const std::string& host);

}  // namespace mds
