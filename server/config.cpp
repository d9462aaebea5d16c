#include "config.h"

#include <CLI/CLI.hpp>

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstring>
#include <random>

namespace mds {

int reserved_http_threads(int http_threads) { return std::max(4, http_threads / 4); }

bool is_loopback_host(const std::string& host) {
  return host == "localhost" || host.rfind("127.", 0) == 0 || host == "::1" || host == "[::1]";
}

namespace {

// The host name (a pod's name in Kubernetes) and 4 random hex digits: two processes on one host
// are two replicas.
std::string default_replica_id() {
  char host[256] = {};
  if (::gethostname(host, sizeof host - 1) != 0 || host[0] == '\0') std::strcpy(host, "replica");
  std::string id;
  for (const char* p = host; *p && id.size() < 48; ++p)
    id += std::isalnum(static_cast<unsigned char>(*p)) || *p == '-' || *p == '.' ? *p : '-';
  std::random_device device;
  char suffix[8];
  std::snprintf(suffix, sizeof suffix, "-%04x", static_cast<unsigned>(device() & 0xFFFF));
  return id + suffix;
}

// The settings that only make sense together; "" when they do.
std::string inconsistency(ServerConfig& c) {
  const int long_slots = c.http_threads - reserved_http_threads(c.http_threads);
  if (c.max_sse_clients == 0) c.max_sse_clients = static_cast<std::size_t>(c.http_threads / 2);
  if (c.max_sse_clients > static_cast<std::size_t>(long_slots))
    return "--max-sse-clients " + std::to_string(c.max_sse_clients) + " must be at most " +
           std::to_string(long_slots) + " with --http-threads " + std::to_string(c.http_threads) + ": " +
           std::to_string(reserved_http_threads(c.http_threads)) + " threads stay free for probes and polls";
  if (c.replica_id.empty()) c.replica_id = default_replica_id();
  const bool plain_name =
      c.replica_id.size() <= 64 && std::all_of(c.replica_id.begin(), c.replica_id.end(), [](char ch) {
        return std::isalnum(static_cast<unsigned char>(ch)) || ch == '-' || ch == '_' || ch == '.';
      });
  if (!plain_name) return "--replica-id must be 1 to 64 letters, digits, '-', '_' or '.'";
  if (!is_loopback_host(c.host) && c.api_key.empty() && !c.allow_unauthenticated)
    return "refusing to serve " + c.host +
           " without an API key: anyone who reaches it could use it. Set one with "
           "--api-key KEY (or MESHDENOISE_API_KEY), or bind 127.0.0.1; --allow-unauthenticated serves without one";
  return "";
}

}  // namespace

std::optional<ServerConfig> parse_config(int argc, char** argv, int& exit_code) {
  ServerConfig c;
  CLI::App app{"meshdenoise-server: HTTP job service for feature-preserving mesh denoising"};
  auto opt = [&](const char* flag, auto& value, const char* env, const char* help) {
    return app.add_option(flag, value, help)->envname(env)->capture_default_str();
  };
  opt("--host", c.host, "MESHDENOISE_HOST", "address to bind");
  opt("--port", c.port, "MESHDENOISE_PORT", "port to bind (0 = any free port)")->check(CLI::Range(0, 65535));
  opt("--workers", c.workers, "MESHDENOISE_WORKERS", "jobs that run at once")->check(CLI::Range(1, 256));
  opt("--threads-per-job", c.threads_per_job, "MESHDENOISE_THREADS_PER_JOB",
      "core threads per job (0 = all cores; one for a mesh under 50,000 triangles, and for the "
      "iterations where one thread is faster beside other work)")
      ->check(CLI::Range(0, 1024));
  opt("--http-threads", c.http_threads, "MESHDENOISE_HTTP_THREADS", "threads serving requests")
      ->check(CLI::Range(8, 1024));
  opt("--max-upload-bytes", c.max_upload_bytes, "MESHDENOISE_MAX_UPLOAD_BYTES", "largest accepted body");
  opt("--max-vertices", c.max_vertices, "MESHDENOISE_MAX_VERTICES", "largest accepted mesh");
  opt("--sync-max-vertices", c.sync_max_vertices, "MESHDENOISE_SYNC_MAX_VERTICES",
      "largest mesh for POST /v1/denoise");
  opt("--queue-size", c.queue_size, "MESHDENOISE_QUEUE_SIZE", "queued jobs before 503")
      ->check(CLI::Range(1, 1000000));
  opt("--max-sse-clients", c.max_sse_clients, "MESHDENOISE_MAX_SSE_CLIENTS",
      "concurrent event streams (0 = half the HTTP threads)");
  // The front holds at most this many sockets; cpp-httplib's select() cannot take a descriptor
  // past FD_SETSIZE (1024), so the limit stays well below it.
  opt("--max-connections", c.max_connections, "MESHDENOISE_MAX_CONNECTIONS", "open connections in all")
      ->check(CLI::Range(8, 900));
  opt("--max-connections-per-client", c.max_connections_per_client, "MESHDENOISE_MAX_CONNECTIONS_PER_CLIENT",
      "open connections per client address (0 = no limit)");
  opt("--header-timeout", c.header_timeout_seconds, "MESHDENOISE_HEADER_TIMEOUT",
      "seconds for a whole request head")
      ->check(CLI::Range(1, 600));
  opt("--idle-timeout", c.idle_timeout_seconds, "MESHDENOISE_IDLE_TIMEOUT",
      "seconds a keep-alive connection may idle")
      ->check(CLI::Range(1, 600));
  opt("--io-timeout", c.io_timeout_seconds, "MESHDENOISE_IO_TIMEOUT",
      "seconds one body read or answer write may wait")
      ->check(CLI::Range(1, 3600));
  opt("--data-dir", c.data_dir, "MESHDENOISE_DATA_DIR", "job store folder (the embedded store)");
  opt("--database-url", c.database_url, "MESHDENOISE_DATABASE_URL",
      "PostgreSQL job store shared by replicas, e.g. postgresql://meshdenoise@db:5432/meshdenoise");
  opt("--replica-id", c.replica_id, "MESHDENOISE_REPLICA_ID",
      "this replica's name in the store and /metrics (default: host name and a random suffix)");
  opt("--lease-seconds", c.lease_seconds, "MESHDENOISE_LEASE_SECONDS",
      "cluster: a running job whose replica has not renewed it for this long is run again")
      ->check(CLI::Range(2, 3600));
  opt("--max-attempts", c.max_attempts, "MESHDENOISE_MAX_ATTEMPTS",
      "runs of a job cut off by a lost replica or a restart before it fails")
      ->check(CLI::Range(1, 100));
  opt("--retention", c.retention_seconds, "MESHDENOISE_RETENTION", "seconds finished jobs are kept")
      ->check(CLI::Range(1, 1 << 30));
  opt("--shutdown-grace", c.shutdown_grace_seconds, "MESHDENOISE_SHUTDOWN_GRACE",
      "seconds running jobs get on SIGTERM");
  opt("--api-key", c.api_key, "MESHDENOISE_API_KEY",
      "require this key (Authorization: Bearer KEY or X-API-Key)");
  app.add_flag("--allow-unauthenticated", c.allow_unauthenticated, "serve beyond loopback without an API key")
      ->envname("MESHDENOISE_ALLOW_UNAUTHENTICATED");
  app.add_flag("--log-json", c.log_json, "log JSON lines")->envname("MESHDENOISE_LOG_JSON");
  app.add_flag("--print-routes", c.print_routes, "print every route as 'METHOD /path' and exit");
  app.add_flag("--print-table-schema", c.print_table_schema,
               "print proto/tables.schema.json from the method table and exit");
  opt("--log-level", c.log_level, "MESHDENOISE_LOG_LEVEL", "trace, debug, info, warn, error");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    exit_code = app.exit(e);
    return std::nullopt;
  }
  if (const std::string why = inconsistency(c); !why.empty()) {
    std::fprintf(stderr, "meshdenoise-server: %s\n", why.c_str());
    exit_code = 2;
    return std::nullopt;
  }
  return c;
}

}  // namespace mds
