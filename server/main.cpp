// meshdenoise-server: wiring only. Configuration -> store -> runner -> API -> HTTP, plus the
// signal thread (SIGTERM/SIGINT: drain, then stop) and the retention janitor.
#include <signal.h>

#include <algorithm>
#include <condition_variable>
#include <cstdio>
#include <thread>

#include "api.h"
#include "backend.h"
#include "config.h"
#include "http_server.h"
#include "job_runner.h"
#include "log.h"
#include "table_json.h"
#include "util/process_settings.h"

namespace {

// Signals go to one thread only (the sigwait of main's signal thread), so no handler runs inside
// library code; a closed peer's SIGPIPE is an error return instead.
sigset_t block_stop_signals() {
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  signal(SIGPIPE, SIG_IGN);
  return signals;
}

mds::RunnerOptions runner_options_for(const mds::ServerConfig& config, const mds::Backend& backend) {
  mds::RunnerOptions options;
  options.workers = config.workers;
  options.threads_per_job = config.threads_per_job;
  options.limits.limit_vertices(config.max_vertices);
  options.owner = config.replica_id;
  options.progress_interval = backend.progress_interval;
  return options;
}

// Removes the finished jobs past their retention, on a thread of its own until stop(): a few times
// per retention period, at most once a minute, at least once a second.
class Janitor {
 public:
  Janitor(mds::JobStore& store, int retention_seconds)
      : store_(store), period_(std::clamp(retention_seconds / 4, 1, 60)), thread_([this] { run(); }) {}
  ~Janitor() { stop(); }
  void stop() {
    if (!thread_.joinable()) return;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stopping_ = true;
    }
    wake_.notify_all();
    thread_.join();
  }

 private:
  void run() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (!wake_.wait_for(lock, period_, [&] { return stopping_; })) {
      auto removed = store_.expire();
      if (removed.ok() && removed.value() > 0)
        mds::log_info("retention: removed " + std::to_string(removed.value()) + " finished jobs");
    }
  }

  mds::JobStore& store_;
  const std::chrono::seconds period_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stopping_ = false;
  std::thread thread_;  // last: starts once the members it reads exist
};

}  // namespace

int main(int argc, char** argv) {
  md::reexec_with_process_settings(argv);
  int exit_code = 0;
  const auto config = mds::parse_config(argc, argv, exit_code);
  if (!config) return exit_code;
  if (config->print_routes) {
    std::fputs(mds::HttpServer::route_list().c_str(), stdout);
    return 0;
  }
  if (config->print_table_schema) {
    std::puts(mds::table_schema_document().dump(2).c_str());
    return 0;
  }
  mds::setup_logging(config->log_json, config->log_level);

  const sigset_t signals = block_stop_signals();

  auto backend = mds::open_backend(*config);
  if (!backend.ok()) {
    mds::log_error(backend.status().message());
    return 1;
  }
  mds::JobStore& store = *backend.value().store;
  mds::JobEvents& events = *backend.value().events;
  mds::Metrics metrics;
  const mds::RunnerOptions runner_options = runner_options_for(*config, backend.value());
  mds::JobRunner runner(runner_options, store, events, metrics);
  runner.start();

  mds::PreviewRendererOptions preview_options;
  preview_options.limits = runner_options.limits;
  mds::PreviewRenderer previews(store, preview_options);
  mds::Api api(*config, store, runner, events, metrics, previews);
  mds::HttpServer http(*config, api, metrics);
  if (!http.bind()) return 1;
  mds::log_info("meshdenoise-server listening on http://" + config->host + ":" + std::to_string(http.port()) +
                " (replica " + config->replica_id + ", " + backend.value().description + ", " +
                std::to_string(config->workers) + " workers, " + std::to_string(backend.value().queued) +
                " jobs queued)");
  std::printf("listening on http://%s:%d\n", config->host.c_str(), http.port());
  std::fflush(stdout);

  Janitor janitor(store, config->retention_seconds);
  std::thread signal_thread([&] {
    int sig = 0;
    sigwait(&signals, &sig);
    mds::log_info("signal " + std::to_string(sig) + ": draining (grace " +
                  std::to_string(config->shutdown_grace_seconds) + " s)");
    // Running jobs get the grace to finish (then go back to the queue, as queued ones stay); then
    // every event stream sends its final event, and requests still in progress get a second.
    runner.drain(std::chrono::seconds(config->shutdown_grace_seconds));
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(1);
    api.close_streams(deadline);
    http.stop(deadline);
  });
  http.listen();  // returns after http.stop()
  janitor.stop();
  signal_thread.join();
  mds::log_info("stopped");
  return 0;
}
