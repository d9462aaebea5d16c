#include "config.h"

#include <CLI/CLI.hpp>

namespace mds {

std::optional<ServerConfig> parse_config(int argc, char** argv, int& exit_code) {
  ServerConfig c;
  CLI::App app{"meshdenoise-server: HTTP job service for feature-preserving mesh denoising"};
  auto opt = [&](const char* flag, auto& value, const char* env, const char* help) {
    return app.add_option(flag, value, help)->envname(env)->capture_default_str();
  };
  opt("--host", c.host, "MESHDENOISE_HOST", "address to bind");
  opt("--port", c.port, "MESHDENOISE_PORT", "port to bind (0 = any free port)")->check(CLI::Range(0, 65535));
  opt("--workers", c.workers, "MESHDENOISE_WORKERS", "jobs that run at once")->check(CLI::Range(1, 256));
  opt("--threads-per-job", c.threads_per_job, "MESHDENOISE_THREADS_PER_JOB", "core threads per job (0 = all cores)")
      ->check(CLI::Range(0, 1024));
  opt("--http-threads", c.http_threads, "MESHDENOISE_HTTP_THREADS", "HTTP connection threads")->check(CLI::Range(2, 4096));
  opt("--max-upload-bytes", c.max_upload_bytes, "MESHDENOISE_MAX_UPLOAD_BYTES", "largest accepted body");
  opt("--max-vertices", c.max_vertices, "MESHDENOISE_MAX_VERTICES", "largest accepted mesh");
  opt("--sync-max-vertices", c.sync_max_vertices, "MESHDENOISE_SYNC_MAX_VERTICES", "largest mesh for POST /v1/denoise");
  opt("--queue-size", c.queue_size, "MESHDENOISE_QUEUE_SIZE", "queued jobs before 503")->check(CLI::Range(1, 1000000));
  opt("--max-sse-clients", c.max_sse_clients, "MESHDENOISE_MAX_SSE_CLIENTS", "concurrent event streams");
  opt("--data-dir", c.data_dir, "MESHDENOISE_DATA_DIR", "job store folder");
  opt("--retention", c.retention_seconds, "MESHDENOISE_RETENTION", "seconds finished jobs are kept")->check(CLI::Range(1, 1 << 30));
  opt("--shutdown-grace", c.shutdown_grace_seconds, "MESHDENOISE_SHUTDOWN_GRACE", "seconds running jobs get on SIGTERM");
  opt("--api-key", c.api_key, "MESHDENOISE_API_KEY", "require this key (Authorization: Bearer KEY or X-API-Key)");
  app.add_flag("--log-json", c.log_json, "log JSON lines")->envname("MESHDENOISE_LOG_JSON");
  app.add_flag("--print-routes", c.print_routes, "print every route as 'METHOD /path' and exit");
  opt("--log-level", c.log_level, "MESHDENOISE_LOG_LEVEL", "trace, debug, info, warn, error");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    exit_code = app.exit(e);
    return std::nullopt;
  }
  return c;
}

}  // namespace mds
