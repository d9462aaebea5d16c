// How soon each method stops after a cancel (a DELETE of a running job, a replica's shutdown):
// on a noisy grid cube, each method runs once to the end and then again with its cancel flag
// raised at 0, 1/8, ..., 7/8 of that run's time; printed per method as a Markdown table, with the
// time to its first progress report (how long a poll sees nothing move).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include "bench_common.h"
#include "mesh/shapes.h"

namespace {

using Clock = std::chrono::steady_clock;
constexpr int kCancelPoints = 8;

double seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

struct StopFigures {
  double run_s = 0, first_report_s = 0;
  std::vector<double> stop_s;  // from the cancel to the return, one per cancel point
};

// One run with the cancel raised `after` its start (never when `after` is negative); the seconds
// from the cancel to the return, or the whole run's seconds when nothing was cancelled.
double timed_run(const md::TriMesh& mesh, const md::MethodSpec& method, int threads, double after,
                 double* first_report_s = nullptr) {
  std::atomic<bool> cancel{false};
  md::RunControl control;
  control.threads = threads;
  control.cancel = &cancel;
  const Clock::time_point start = Clock::now();
  bool reported = false;
  control.on_progress = [&](const md::Progress&) {
    if (!reported && first_report_s) *first_report_s = seconds(Clock::now() - start);
    reported = true;
  };
  std::mutex m;
  std::condition_variable cv;
  bool done = false;
  Clock::time_point raised = start;
  std::thread canceller([&] {
    if (after < 0) return;
    std::unique_lock lock(m);
    cv.wait_for(lock, std::chrono::duration<double>(after), [&] { return done; });
    raised = Clock::now();
    cancel = true;
  });
  const auto result = md::denoise(mesh, {&method, md::default_params(method)}, control);
  const Clock::time_point end = Clock::now();
  {
    std::lock_guard lock(m);
    done = true;
  }
  cv.notify_all();
  canceller.join();
  if (after < 0) return seconds(end - start);
  if (result.ok()) return -1;  // ended before the cancel was raised
  return seconds(end - raised);
}

StopFigures measure(const md::TriMesh& mesh, const md::MethodSpec& method, int threads) {
  StopFigures f;
  f.run_s = timed_run(mesh, method, threads, -1, &f.first_report_s);
  for (int k = 0; k < kCancelPoints; ++k) {
    const double stop = timed_run(mesh, method, threads, f.run_s * k / kCancelPoints);
    if (stop >= 0) f.stop_s.push_back(stop);
  }
  return f;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Seconds from a cancel to the return of each method"};
  int grid = 290, threads = 0;
  std::string methods_list;
  app.add_option("--grid", grid, "faces per cube side (290: about 1M triangles)")->check(CLI::Range(2, 2000));
  app.add_option("--threads", threads, "worker threads; 0 = all cores");
  app.add_option("--methods", methods_list, "comma-separated method names; default all");
  CLI11_PARSE(app, argc, argv);
  std::vector<const md::MethodSpec*> methods = md::all_methods();
  if (!methods_list.empty()) {
    auto parsed = md::bench::parse_methods(methods_list);
    if (!parsed) return 2;
    methods = *parsed;
  }
  const md::TriMesh mesh = md::shapes::add_noise(md::shapes::grid_cube(grid), 0.2, 7);
  std::printf("bench/cancel: %s; noisy cube of %zu triangles, cancel at k/%d of each run\n\n",
              md::bench::machine_line(threads).c_str(), mesh.face_count(), kCancelPoints);
  std::printf("| method | run s | first report s | stop s, median | stop s, max | cancels |\n");
  std::printf("|---|---|---|---|---|---|\n");
  for (const md::MethodSpec* method : methods) {
    StopFigures f = measure(mesh, *method, threads);
    std::sort(f.stop_s.begin(), f.stop_s.end());
    const double median = f.stop_s.empty() ? 0 : f.stop_s[f.stop_s.size() / 2];
    const double worst = f.stop_s.empty() ? 0 : f.stop_s.back();
    std::printf("| %s | %.2f | %.2f | %.3f | %.3f | %zu |\n", method->name.c_str(), f.run_s, f.first_report_s,
                median, worst, f.stop_s.size());
    std::fflush(stdout);
  }
}
