// bench/speed: every method on generated noisy cubes of about 13k, 200k, 1M and 3.7M
// triangles (ntf also on the corpus FanDisk), at 1 thread and at all threads (Google
// Benchmark). Counters: seconds per iteration of the method, triangle-iterations per second,
// peak resident memory of the run. Filter with --benchmark_filter (e.g. 'ntf/' or '/1000' for
// the 1M mesh). Also the 1M and 3.7M cubes in a scanner's order (vertices shuffled) and the
// bunny of ../shared Loop-subdivided to 3.76M triangles in the subdivider's order, run by the
// core in that order and as the pipeline runs them (sorted for locality first). Ends with
// Markdown tables, the last ones the scan-scale targets and the scan-ordered cases.
// With --contended, runs instead ntf and adaptive at FanDisk, 200k, 1M and 3.7M at 1 thread and
// at all threads, on the quiet machine and then with one busy-looping process of its own beside
// them, and ends with that table (what a shared build box or a second job does to the loops).
#include <benchmark/benchmark.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <tuple>

#include "bench_common.h"
#include "denoise/methods.h"
#include "mesh/shapes.h"
#include "pipeline/spatial_order.h"
#include "util/process_settings.h"

namespace {

// Peak resident set since the last reset (Linux: writing 5 to clear_refs resets VmHWM).
void reset_peak_memory() { std::ofstream("/proc/self/clear_refs") << "5"; }
double peak_memory_mb() {
  std::ifstream f("/proc/self/status");
  for (std::string line; std::getline(f, line);)
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  return 0.0;
}

// Grid resolution per size label (thousands of triangles): 12 n^2 triangles.
const std::map<int, int> kGrid = {{13, 33}, {200, 129}, {1000, 289}, {3700, 555}};
constexpr int kFanDisk = 0;          // size label of the FanDisk case (ntf only; read from ../shared)
constexpr int kShuffled = 100000;    // added to a size label: the same cube, its vertices in a random order
constexpr int kBunny = -1;           // the Loop-subdivided bunny in the subdivider's order (../shared)
constexpr int kBunnyPresorted = -2;  // the same mesh, renumbered for locality beforehand

// `mesh` with its vertices in a random (fixed) order and its triangles renumbered: the order a
// scanner or a subdivision writes is as far from the grid's as this.
md::TriMesh shuffled(const md::TriMesh& mesh) {
  std::vector<uint32_t> to(mesh.vertex_count());
  for (uint32_t v = 0; v < to.size(); ++v) to[v] = v;
  std::shuffle(to.begin(), to.end(), std::mt19937(11));
  md::TriMesh out;
  out.positions.resize(mesh.vertex_count());
  for (std::size_t v = 0; v < to.size(); ++v) out.positions[to[v]] = mesh.positions[v];
  for (const md::Triangle& t : mesh.triangles) out.triangles.push_back({to[t[0]], to[t[1]], to[t[2]]});
  return out;
}

std::filesystem::path shared_data() {
  return std::filesystem::path(MESHDENOISE_SOURCE_DIR).parent_path() / "shared" / "data";
}

// The bunny of ../shared (3,674 triangles) after five rounds of Loop subdivision (3.76M), noisy
// (sigma 0.2 of the mean edge), in the subdivider's order; `presorted`: renumbered beforehand as
// the pipeline renumbers a file.
std::optional<md::TriMesh> subdivided_bunny(bool presorted, std::string& why) {
  auto bunny = md::bench::read_off_file(shared_data() / "sources" / "bunny_npm.off", why);
  if (!bunny) return std::nullopt;
  md::TriMesh noisy = md::shapes::add_noise(md::shapes::loop_subdivided(*bunny, 5), 0.2, 7);
  if (!presorted) return noisy;
  md::WeldedMesh sorted{std::move(noisy), {}};
  sorted.to_welded.assign(sorted.mesh.vertex_count(), 0);  // the map is not used
  md::sort_spatially(sorted);
  return std::move(sorted.mesh);
}

// The mesh of a size label, or null (with the reason in `why`) when it cannot be had.
const md::TriMesh* mesh_of(int kilo_triangles, std::string& why) {
  static std::map<int, std::unique_ptr<md::TriMesh>> cache;
  auto& slot = cache[kilo_triangles];
  if (slot) return slot.get();
  cache.clear();  // keep one mesh in memory at a time
  std::optional<md::TriMesh> mesh;
  if (kilo_triangles == kFanDisk) {
    mesh = md::bench::read_off_file(shared_data() / "corpus" / "fandisk" / "noisy_gauss_s0.20.off", why);
  } else if (kilo_triangles == kBunny || kilo_triangles == kBunnyPresorted) {
    mesh = subdivided_bunny(kilo_triangles == kBunnyPresorted, why);
  } else {
    const int grid = kGrid.at(kilo_triangles % kShuffled);
    md::TriMesh cube = md::shapes::add_noise(md::shapes::grid_cube(grid), 0.2, 7);
    mesh = kilo_triangles >= kShuffled ? shuffled(cube) : std::move(cube);
  }
  if (!mesh) return nullptr;
  return (cache[kilo_triangles] = std::make_unique<md::TriMesh>(std::move(*mesh))).get();
}

// One busy-looping process beside the runs of a contended case, as another job or a build on a
// shared machine: forked for the case and killed after it; it also dies with this process, and
// after an hour in any case.
class BusyNeighbour {
 public:
  BusyNeighbour() : pid_(::fork()) {
    if (pid_ != 0) return;
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    ::alarm(3600);
    std::atomic<unsigned long> spins{0};
    for (;;) spins.fetch_add(1, std::memory_order_relaxed);
  }
  ~BusyNeighbour() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
  }
  BusyNeighbour(const BusyNeighbour&) = delete;
  BusyNeighbour& operator=(const BusyNeighbour&) = delete;

 private:
  pid_t pid_;
};

// `sort_first`: as the pipeline runs a file, renumbered for locality first (that time included).
void run_method(benchmark::State& state, const md::MethodSpec& method, bool sort_first = false) {
  const int kilo = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  std::string why;
  const md::TriMesh* mesh_or_null = mesh_of(kilo, why);
  if (!mesh_or_null) {
    state.SkipWithError(why.c_str());  // the loop below is then never entered
    return;
  }
  const md::TriMesh& mesh = *mesh_or_null;
  const md::ParamValues values = md::default_params(method);
  md::RunControl control;
  control.threads = threads;
  const int iterations = static_cast<int>(values.at("iterations"));
  static int previous_threads = 1;  // of the run before this one
  if (threads == 1 && previous_threads > 1)
    std::this_thread::sleep_for(std::chrono::seconds(1));  // workers asleep
  previous_threads = md::resolved_thread_count(threads);
  double peak = 0, best = INFINITY;
  std::vector<md::StageTime> stages;  // summed over the runs
  int outer_iterations = 0;
  std::optional<BusyNeighbour> neighbour;
  if (state.range(2) != 0) neighbour.emplace();
  for (auto _ : state) {
    md::WeldedMesh local;
    if (sort_first) local = {mesh, std::vector<uint32_t>(mesh.vertex_count(), 0)};  // the map is not used
    reset_peak_memory();
    const auto start = std::chrono::steady_clock::now();
    if (sort_first) md::sort_spatially(local);
    auto result = md::denoise(sort_first ? local.mesh : mesh, method, values, control);
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    if (!result.ok()) state.SkipWithError(result.status().message().c_str());
    benchmark::DoNotOptimize(result);
    peak = std::max(peak, peak_memory_mb());
    if (!result.ok()) continue;
    for (const md::StageTime& s : result.value().stages) md::add_stage_time(stages, s.name, s.seconds);
    outer_iterations += result.value().iterations_run;
  }
  // Seconds per outer iteration of each stage (ntf's stages; other methods report what they time).
  const double per_outer = std::max(1, outer_iterations);
  for (const md::StageTime& s : stages)
    if (s.name != "saliency") state.counters[s.name + "_s"] = s.seconds / per_outer;
  state.counters["best_s"] = best;  // fastest single run: the figure the targets are read against
  const double per_run = state.iterations();
  state.counters["triangles"] = static_cast<double>(mesh.face_count());
  state.counters["vertices"] = static_cast<double>(mesh.vertex_count());
  state.counters["edge_index_distance"] = md::mean_edge_index_distance(mesh);
  state.counters["threads"] = md::resolved_thread_count(threads);
  state.counters["busy"] = static_cast<double>(state.range(2));
  state.counters["s_per_iter"] =
      benchmark::Counter(per_run * iterations, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["tri_iter_per_s"] = benchmark::Counter(
      per_run * iterations * static_cast<double>(mesh.face_count()), benchmark::Counter::kIsRate);
  state.counters["peak_MB"] = peak;
}

// The cases the scan-scale targets name: ntf on the FanDisk, 1M and 3.7M.
bool is_target_case(const md::MethodSpec& method, int kilo) {
  return method.name == "ntf" && (kilo == kFanDisk || kilo >= 1000);
}

// Every 1-thread run of the grid comes before the first multi-threaded one: after a parallel
// region, OpenMP's idle workers spin for a while, and a 1-thread run next to a spinning worker
// is measured up to 1.6x too slow (seen here). The table is sorted back by method and size.
void register_grid() {
  const int all = md::resolved_thread_count(0);
  for (int threads : {1, all}) {
    if (threads == all && all == 1) continue;
    for (const md::MethodSpec* method : md::all_methods()) {
      for (const auto& [kilo, grid] : kGrid) {
        if (is_target_case(*method, kilo)) continue;  // in the rounds below
        const std::string name = method->name + "/" + std::to_string(kilo) + "k";
        auto* b = benchmark::RegisterBenchmark(name.c_str(),
                                               [method](benchmark::State& s) { run_method(s, *method); });
        b->Args({kilo, threads, 0})
            ->ArgNames({"ktri", "threads", "busy"})
            ->Unit(benchmark::kSecond)
            ->UseRealTime();
        b->Iterations(kilo >= 1000 ? 1 : (kilo >= 200 ? 2 : 10));
      }
    }
  }
}

// The target cases in three rounds, each case at 1 thread and then at all threads, so that the
// two runs of a pair land in the same spell of the shared machine and their ratio is the
// 2-thread speed-up, not the difference between two spells (run 1-thread-first like the grid,
// a pair was ~7 minutes apart, and the ratio moved 1.4-2.1x between whole runs). run_method
// pauses before a 1-thread run that follows a multi-threaded one (see above). The tables keep
// the fastest of the three runs of each case.
void register_target_rounds() {
  const int all = md::resolved_thread_count(0);
  const std::pair<const char*, int> cases[] = {{"fandisk", kFanDisk}, {"1000k", 1000}, {"3700k", 3700}};
  for (int round = 0; round < 3; ++round) {
    for (const auto& [label, kilo] : cases) {
      for (int threads : {1, all}) {
        if (threads == all && all == 1) continue;
        auto* b =
            benchmark::RegisterBenchmark((std::string("ntf/") + label).c_str(),
                                         [](benchmark::State& s) { run_method(s, *md::find_method("ntf")); });
        b->Args({kilo, threads, 0})
            ->ArgNames({"ktri", "threads", "busy"})
            ->Unit(benchmark::kSecond)
            ->UseRealTime();
        b->Iterations(kilo == kFanDisk ? 20 : 1);
      }
    }
  }
}

// The scan-ordered cases at all threads, after the grid-order rounds they are compared with: ntf
// on the shuffled 1M and 3.7M cubes and on the Loop-subdivided bunny, in the file's order and
// sorted first as the pipeline runs them, and the bunny renumbered beforehand (what a file in a
// good order costs; the pipeline's check that leaves it alone included).
void register_scan_order() {
  struct ScanCase {
    std::string name;
    int label;
    bool sort_first;
  };
  std::vector<ScanCase> cases;
  for (int kilo : {1000, 3700}) {
    const std::string name = "ntf/" + std::to_string(kilo) + "k-shuffled";
    cases.push_back({name, kShuffled + kilo, false});
    cases.push_back({name + "-sorted", kShuffled + kilo, true});
  }
  cases.push_back({"ntf/bunny-loop5-shuffled", kBunny, false});
  cases.push_back({"ntf/bunny-loop5-shuffled-sorted", kBunny, true});
  cases.push_back({"ntf/bunny-loop5-presorted", kBunnyPresorted, true});
  for (const ScanCase& c : cases) {
    auto* b = benchmark::RegisterBenchmark(c.name.c_str(), [sort_first = c.sort_first](benchmark::State& s) {
      run_method(s, *md::find_method("ntf"), sort_first);
    });
    b->Args({c.label, md::resolved_thread_count(0), 0})->ArgNames({"ktri", "threads", "busy"});
    b->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);
  }
}

// --contended: ntf and adaptive at each size, the quiet pair of runs (1 thread, the default) and
// then the pair with a busy process beside them, one size after the other so that the four runs
// of a row land in the same spell of the shared machine.
void register_contended() {
  const std::pair<const char*, int> cases[] = {
      {"fandisk", kFanDisk}, {"200k", 200}, {"1000k", 1000}, {"3700k", 3700}};
  for (const char* method_name : {"ntf", "adaptive"}) {
    const md::MethodSpec* method = md::find_method(method_name);
    for (const auto& [label, kilo] : cases) {
      for (int busy : {0, 1}) {
        for (int threads : {1, 0}) {  // 0: the default, all cores (one below 50k triangles)
          auto* b = benchmark::RegisterBenchmark((std::string(method_name) + "/" + label).c_str(),
                                                 [method](benchmark::State& s) { run_method(s, *method); });
          b->Args({kilo, threads, busy})->ArgNames({"ktri", "threads", "busy"});
          b->Unit(benchmark::kSecond)
              ->UseRealTime()
              ->Iterations(kilo == kFanDisk ? 10 : (kilo < 1000 ? 3 : 1));
        }
      }
    }
  }
}

bool is_scan_case(const std::string& name) {
  return name.find("-shuffled") != std::string::npos || name.find("-presorted") != std::string::npos;
}

// Console output as usual, then the same runs as one Markdown table (the README's speed table).
class MarkdownReporter : public benchmark::ConsoleReporter {
 public:
  explicit MarkdownReporter(bool contended) : contended_(contended) {}

  // Keeps one row per case: the fastest repetition (aggregates and skipped cases are left out).
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      if (r.run_type == Run::RT_Aggregate || r.error_occurred) continue;
      auto same = std::find_if(rows_.begin(), rows_.end(),
                               [&](const Run& o) { return o.benchmark_name() == r.benchmark_name(); });
      if (same == rows_.end()) {
        rows_.push_back(r);
      } else if (r.GetAdjustedRealTime() < same->GetAdjustedRealTime()) {
        *same = r;
      }
    }
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    if (contended_) return print_contended();
    auto key = [](const Run& r) {
      const std::string name = r.benchmark_name();
      const md::MethodSpec* method = md::find_method(name.substr(0, name.find('/')));
      const auto& all = md::all_methods();
      const auto place =
          method && method->is_default ? -1 : std::find(all.begin(), all.end(), method) - all.begin();
      return std::make_tuple(place, r.counters.at("triangles").value, r.counters.at("threads").value);
    };
    std::stable_sort(rows_.begin(), rows_.end(), [&](const Run& a, const Run& b) { return key(a) < key(b); });
    std::printf(
        "\n| method | triangles | threads | seconds | s per iteration | triangle-iterations/s | peak MB |\n"
        "|---|---|---|---|---|---|---|\n");
    for (const Run& r : rows_) {
      if (is_scan_case(r.benchmark_name())) continue;  // a table of their own
      auto counter = [&](const char* name) {
        auto it = r.counters.find(name);
        if (it == r.counters.end()) return 0.0;
        return it->second.value;  // rates are already final when reported
      };
      const std::string name = r.benchmark_name();
      std::printf("| %s | %.0f | %.0f | %.3f | %.4f | %.3g | %.0f |\n",
                  name.substr(0, name.find('/')).c_str(), counter("triangles"), counter("threads"),
                  r.GetAdjustedRealTime(), counter("s_per_iter"), counter("tri_iter_per_s"),
                  counter("peak_MB"));
    }
    std::printf(
        "\nntf, seconds per outer iteration by stage (tensors: normals, Eq. 7, eigen-decomposition, "
        "classes; edges: rho; smoothing: T = 3 passes of Eq. 17-18; update: §4.6):\n\n"
        "| triangles | threads | tensors | edges | smoothing | update |\n|---|---|---|---|---|---|\n");
    for (const Run& r : rows_) {
      if (r.benchmark_name().rfind("ntf/", 0) != 0 || is_scan_case(r.benchmark_name())) continue;
      auto value = [&](const char* name) { return r.counters.at(name).value; };
      std::printf("| %.0f | %.0f | %.4f | %.4f | %.4f | %.4f |\n", value("triangles"), value("threads"),
                  value("tensors_s"), value("edges_s"), value("smoothing_s"), value("update_s"));
    }
    print_memory_floor();
    print_targets();
    print_scan_order();
  }

  // The scan-ordered meshes against the same meshes in a good order (the cube's grid, the bunny
  // renumbered beforehand): what the file's order costs the core, and what is left of it once the
  // pipeline has sorted the mesh (fastest single runs; the target: sorted / good <= 1.2).
  void print_scan_order() const {
    const int all = md::resolved_thread_count(0);
    std::printf(
        "\nScan-ordered inputs (ntf, %d threads; the cubes' vertices shuffled, the bunny in the Loop "
        "subdivider's order; sorted: pipeline/spatial_order first, its time included; d: mean index "
        "distance along an edge):\n\n"
        "| mesh | good order | file order | file order, sorted | sorted / good |\n|---|---|---|---|---|\n",
        all);
    const std::pair<std::string, std::string> meshes[] = {
        {"ntf/1000k", "ntf/1000k-shuffled"},
        {"ntf/3700k", "ntf/3700k-shuffled"},
        {"ntf/bunny-loop5-presorted", "ntf/bunny-loop5-shuffled"}};
    for (const auto& [good_name, file_name] : meshes) {
      const Run *good = find(good_name, all), *file = find(file_name, all),
                *sorted = find(file_name + "-sorted", all);
      if (!good || !file || !sorted) continue;
      auto seconds = [](const Run* r) { return r->counters.at("best_s").value; };
      auto distance = [](const Run* r) { return r->counters.at("edge_index_distance").value; };
      std::printf("| %s, %.0f triangles | %.3f s (d %.0f) | %.3f s (d %.0f) | %.3f s | %.2fx%s |\n",
                  file_name.substr(4, file_name.find('-') - 4).c_str(), file->counters.at("triangles").value,
                  seconds(good), distance(good), seconds(file), distance(file), seconds(sorted),
                  seconds(sorted) / seconds(good),
                  seconds(sorted) / seconds(good) <= 1.2 ? "" : " (**> 1.2x**)");
    }
  }

  // The scan-scale issue's table: ntf's wall time at 2 threads against the targets, and the
  // 2-thread speed-up (fastest single runs of the repeated cases).
  void print_targets() const {
    struct Target {
      const char* mesh;
      const char* case_name;
      double seconds;      // target at 2 threads
      bool needs_scaling;  // 2 threads >= 1.7x 1 thread
    };
    const Target targets[] = {{"FanDisk (corpus, sigma 0.2)", "ntf/fandisk", 0.060, false},
                              {"1M-triangle noisy cube", "ntf/1000k", 3.0, true},
                              {"3.7M-triangle noisy cube (Bimba scale)", "ntf/3700k", 10.0, true}};
    const int all = md::resolved_thread_count(0);  // 2 on the machine the targets are set for
    std::printf(
        "\nScan-scale targets (ntf, default parameters; three rounds of each case at 1 thread, then at %d; "
        "fastest single run of each):\n\n"
        "| mesh | triangles | %d threads | target | 1 thread | %d threads / 1 thread |\n|---|---|---|---|---|---|\n",
        all, all, all);
    for (const Target& t : targets) {
      const Run* one = find(t.case_name, 1);
      const Run* two = find(t.case_name, all);
      if (!one || !two) {
        std::printf("| %s | - | not run | <= %g s | not run | - |\n", t.mesh, t.seconds);
        continue;
      }
      const double s1 = one->counters.at("best_s").value, s2 = two->counters.at("best_s").value;
      const double ratio = s1 / s2;
      std::printf("| %s | %.0f | %.3f s | <= %g s: %s | %.3f s | %.2fx%s |\n", t.mesh,
                  two->counters.at("triangles").value, s2, t.seconds, s2 <= t.seconds ? "met" : "**not met**",
                  s1, ratio,
                  t.needs_scaling ? (ratio >= 1.7 ? " (>= 1.7x: met)" : " (>= 1.7x: **not met**)") : "");
    }
  }

  const Run* find(const std::string& case_name, int threads, int busy = 0) const {
    for (const Run& r : rows_) {
      const std::string name = r.benchmark_name();
      if (name.rfind(case_name + "/", 0) == 0 && r.counters.at("threads").value == threads &&
          r.counters.at("busy").value == busy)
        return &r;
    }
    return nullptr;
  }

  // The --contended table: mean seconds of a run (under contention the typical run is the
  // figure, not the luckiest), quiet and beside a busy process, with the two targets: beside a
  // busy process the default (all cores) is never slower than one thread; quiet, it gives >= 1.8x
  // from 1M up.
  void print_contended() const {
    const int all = md::resolved_thread_count(0);
    const char* policy = std::getenv("OMP_WAIT_POLICY");
    std::printf(
        "\nA busy process beside the method (mean seconds per run; OMP_WAIT_POLICY=%s):\n\n"
        "| method | mesh | quiet, 1 thread | quiet, default | speed-up | busy, 1 thread | busy, default | "
        "default / 1, busy |\n|---|---|---|---|---|---|---|---|\n",
        policy ? policy : "(unset)");
    for (const char* method : {"ntf", "adaptive"}) {
      for (const char* size : {"fandisk", "200k", "1000k", "3700k"}) {
        const std::string name = std::string(method) + "/" + size;
        const Run *q1 = find(name, 1), *q2 = find(name, all), *b1 = find(name, 1, 1),
                  *b2 = find(name, all, 1);
        if (!q1 || !q2 || !b1 || !b2) continue;
        const double quiet = q1->GetAdjustedRealTime() / q2->GetAdjustedRealTime();
        const double busy = b2->GetAdjustedRealTime() / b1->GetAdjustedRealTime();
        const bool large = q1->counters.at("triangles").value >= 1e6;
        std::printf("| %s | %.0f triangles | %.3f s | %.3f s | %.2fx%s | %.3f s | %.3f s | %.2f%s |\n",
                    method, q1->counters.at("triangles").value, q1->GetAdjustedRealTime(),
                    q2->GetAdjustedRealTime(), quiet,
                    large ? (quiet >= 1.8 ? " (>= 1.8x: met)" : " (>= 1.8x: **not met**)") : "",
                    b1->GetAdjustedRealTime(), b2->GetAdjustedRealTime(), busy,
                    busy <= 1.0 ? " (<= 1: met)" : " (<= 1: **not met**)");
      }
    }
  }

  // The least each ntf stage must move through memory per outer iteration (every array it reads
  // or writes, once), the time that takes at this machine's stream rate (12 GB/s on one core,
  // 17 GB/s on two, measured for the scan-scale issue), and how far the measured stage is above it.
  void print_memory_floor() const {
    std::printf(
        "\nntf per outer iteration against the memory floor (bytes each stage must touch at the least; floor "
        "= bytes / (12 GB/s on 1 thread, 17 GB/s on 2); x = measured / floor):\n\n"
        "| triangles | threads | tensors MB, floor ms, x | edges | smoothing | update |\n|---|---|---|---|---|---|\n");
    for (const Run& r : rows_) {
      if (r.benchmark_name().rfind("ntf/", 0) != 0 || is_scan_case(r.benchmark_name())) continue;
      auto value = [&](const char* name) { return r.counters.at(name).value; };
      const double v = value("vertices"), f = value("triangles"),
                   e = 3.0 * f;                       // directed edges of a closed mesh
      const double csr_v = 4.0 * v, csr_e = 4.0 * e;  // offsets, neighbour ids
      // tensors: positions 24 V and triangles 12 F read, face normals and three corner weights
      // written then read (2 x 48 F), vertex->face CSR with corners (4 V + 15 F), six-entry tensors
      // 48 V, normals 24 V, classes V written.
      const double tensors = 24 * v + 12 * f + 96 * f + 4 * v + 15 * f + 48 * v + 24 * v + v;
      // edges: neighbour CSR, positions, normals read; rho 8 E written.
      const double edges = csr_v + csr_e + 24 * v + 24 * v + 8 * e;
      // smoothing, per pass: tensors 48 V read and 48 V written, positions, classes, CSR, rho.
      const double smoothing = 3 * (96 * v + 24 * v + v + csr_v + csr_e + 8 * e);
      // update: tensors, positions, classes, fixed flags, CSR, rho read; displacements 24 V written,
      // then read with the positions read and written to apply them.
      const double update = 48 * v + 24 * v + 2 * v + csr_v + csr_e + 8 * e + 24 * v + 24 * v + 48 * v;
      const double rate = value("threads") > 1 ? 17e9 : 12e9;
      std::printf("| %.0f | %.0f |", f, value("threads"));
      const std::pair<double, const char*> stages[] = {
          {tensors, "tensors_s"}, {edges, "edges_s"}, {smoothing, "smoothing_s"}, {update, "update_s"}};
      for (const auto& [bytes, counter] : stages)
        std::printf(" %.0f MB, %.1f ms, %.1fx |", bytes / 1e6, bytes / rate * 1e3,
                    value(counter) / (bytes / rate));
      std::printf("\n");
    }
  }

 private:
  bool contended_;
  std::vector<Run> rows_;
};

}  // namespace

int main(int argc, char** argv) {
  md::reexec_with_process_settings(argv);
  std::printf("bench/speed: %s\n", md::bench::machine_line(0).c_str());
  const auto contended_flag = std::find(argv + 1, argv + argc, std::string("--contended"));
  const bool contended = contended_flag != argv + argc;
  if (contended) {
    std::rotate(contended_flag, contended_flag + 1, argv + argc);  // not a Google Benchmark flag
    --argc;
    register_contended();
  } else {
    register_grid();
    register_target_rounds();
    register_scan_order();
  }
  benchmark::Initialize(&argc, argv);
  MarkdownReporter reporter(contended);
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
