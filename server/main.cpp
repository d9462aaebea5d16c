// meshdenoise-server: wiring only. Configuration -> store -> queue -> API -> HTTP, plus the
// signal thread (SIGTERM/SIGINT: drain, then stop) and the retention janitor.
#include <signal.h>
#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>

#include <condition_variable>
#include <cstdio>
#include <thread>

#include "api.h"
#include "config.h"
#include "http_server.h"
#include "job_queue.h"
#include "job_store.h"

namespace {

void setup_logging(const mds::ServerConfig& c) {
  auto logger = spdlog::stderr_logger_mt("meshdenoise");
  spdlog::set_default_logger(logger);
  spdlog::set_level(spdlog::level::from_str(c.log_level));
  if (c.log_json) {
    spdlog::set_pattern(R"({"time":"%Y-%m-%dT%H:%M:%S.%eZ","level":"%l","event":%v})", spdlog::pattern_time_type::utc);
  } else {
    spdlog::set_pattern("%Y-%m-%dT%H:%M:%S.%e %l %v", spdlog::pattern_time_type::utc);
  }
}

}  // namespace

int main(int argc, char** argv) {
  int exit_code = 0;
  const auto config = mds::parse_config(argc, argv, exit_code);
  if (!config) return exit_code;
  if (config->print_routes) {
    std::fputs(mds::HttpServer::route_list().c_str(), stdout);
    return 0;
  }
  setup_logging(*config);

  // Signals go to one thread only (sigwait below), so no handler runs inside library code.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  signal(SIGPIPE, SIG_IGN);

  mds::JobStore store({config->data_dir, std::chrono::seconds(config->retention_seconds)});
  auto recovered = store.open();
  if (!recovered.ok()) {
    spdlog::error("{}", recovered.status().message());
    return 1;
  }
  mds::Metrics metrics;
  mds::QueueOptions queue_options;
  queue_options.workers = config->workers;
  queue_options.threads_per_job = config->threads_per_job;
  queue_options.capacity = std::max(config->queue_size, recovered.value().size());
  queue_options.limits.max_vertices = config->max_vertices;
  queue_options.limits.max_triangles = 4 * config->max_vertices;
  mds::JobQueue queue(queue_options, store, metrics);
  for (const auto& job : recovered.value()) queue.submit(job);
  queue.start();

  mds::Api api(*config, store, queue, metrics);
  mds::HttpServer http(*config, api, metrics);
  if (!http.bind()) return 1;
  spdlog::info("meshdenoise-server listening on http://{}:{} (data {}, {} workers, {} jobs re-queued)", config->host,
               http.port(), config->data_dir, config->workers, recovered.value().size());
  std::printf("listening on http://%s:%d\n", config->host.c_str(), http.port());
  std::fflush(stdout);

  std::mutex stop_mutex;
  std::condition_variable stop_cv;
  bool stopping = false;
  std::thread janitor([&] {
    std::unique_lock<std::mutex> lock(stop_mutex);
    while (!stop_cv.wait_for(lock, std::chrono::seconds(60), [&] { return stopping; })) {
      const std::size_t removed = store.expire(mds::Clock::now());
      if (removed) spdlog::info("retention: removed {} finished jobs", removed);
    }
  });
  std::thread signal_thread([&] {
    int sig = 0;
    sigwait(&signals, &sig);
    spdlog::info("signal {}: draining (grace {} s)", sig, config->shutdown_grace_seconds);
    queue.drain(std::chrono::seconds(config->shutdown_grace_seconds));
    http.stop();
  });
  http.listen();  // returns after http.stop()
  {
    std::lock_guard<std::mutex> lock(stop_mutex);
    stopping = true;
  }
  stop_cv.notify_all();
  janitor.join();
  signal_thread.join();
  spdlog::info("stopped");
  return 0;
}
