// Bounded load on the real server over loopback: JOBS submissions of small noisy meshes from
// CLIENTS concurrent clients (retrying on 503 backpressure), while pollers read job status and
// followers read event streams. Then every accepted job must have finished with the result the
// core gives for its input here (the same code, one thread per job: the same numbers), no
// answer may be a 5xx other than 503, and the server's memory must come back to its baseline.
// Prints the counts and the status-poll latencies; exits 1 when a check fails. It starts and
// stops its own server and stops by itself.
//   load [--jobs 200] [--clients 16] [--pollers 4] [--followers 4] [--workers 2]
// (md headers first: httplib.h's <resolv.h> breaks Eigen when included before it.)
#include "io/mesh_io.h"
#include "pipeline/denoise_document.h"
#include "server_process.h"
#include "util/huge_pages.h"

#include <httplib.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <fstream>
#include <map>
#include <mutex>
#include <random>
#include <thread>

namespace {

using nlohmann::json;
constexpr int kDistinctMeshes = 8;

struct Load {
  std::mutex mutex;
  std::map<int, int> statuses;                        // HTTP status -> answers
  int no_answer = 0;                                  // transport errors
  std::vector<std::pair<std::string, int>> accepted;  // job id, which input
  std::vector<double> poll_ms;
  int streams_finished = 0, streams_without_end = 0;
  std::atomic<int> next{0};
  std::atomic<bool> finished{false};

  void count(const httplib::Result& res) {
    std::lock_guard<std::mutex> lock(mutex);
    if (res)
      ++statuses[res->status];
    else
      ++no_answer;
  }
  std::string pick(std::mt19937& rng) {
    std::lock_guard<std::mutex> lock(mutex);
    if (accepted.empty()) return {};
    return accepted[std::uniform_int_distribution<std::size_t>(0, accepted.size() - 1)(rng)].first;
  }
};

long rss_kb(pid_t pid, const char* field = "VmRSS:") {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind(field, 0) == 0) return std::stol(line.substr(std::strlen(field)));
  return -1;
}

void submitter(int port, int jobs, const std::vector<std::string>& inputs, Load& load) {
  httplib::Client client("127.0.0.1", port);
  for (int k = load.next++; k < jobs; k = load.next++) {
    for (;;) {
      auto res = client.Post("/v1/jobs", inputs[k % kDistinctMeshes], "model/gltf-binary");
      load.count(res);
      if (res && res->status == 503) {  // backpressure: wait as Retry-After asks (shortened), then again
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
        continue;
      }
      if (res && res->status == 202) {
        std::lock_guard<std::mutex> lock(load.mutex);
        load.accepted.emplace_back(json::parse(res->body)["id"].get<std::string>(), k % kDistinctMeshes);
      }
      break;
    }
  }
}

void poller(int port, unsigned seed, Load& load) {
  httplib::Client client("127.0.0.1", port);
  std::mt19937 rng(seed);
  while (!load.finished) {
    const std::string id = load.pick(rng);
    if (!id.empty()) {
      const auto t0 = std::chrono::steady_clock::now();
      auto res = client.Get(("/v1/jobs/" + id).c_str());
      const double ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      load.count(res);
      std::lock_guard<std::mutex> lock(load.mutex);
      load.poll_ms.push_back(ms);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

void follower(int port, unsigned seed, Load& load) {
  httplib::Client client("127.0.0.1", port);
  client.set_read_timeout(60);
  std::mt19937 rng(seed);
  while (!load.finished) {
    const std::string id = load.pick(rng);
    if (id.empty()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      continue;
    }
    std::string events;
    auto res = client.Get(("/v1/jobs/" + id + "/events").c_str(), [&](const char* d, size_t n) {
      events.append(d, n);
      return true;
    });
    load.count(res);
    std::lock_guard<std::mutex> lock(load.mutex);
    if (events.find("event: succeeded\n") != std::string::npos)
      ++load.streams_finished;
    else
      ++load.streams_without_end;
  }
}

// The job's result against the core's output for the same input, as float32 (glb stores floats).
bool result_is_correct(httplib::Client& client, const std::string& id,
                       const std::vector<md::Vec3>& expected) {
  auto res = client.Get(("/v1/jobs/" + id + "/result").c_str());
  if (!res || res->status != 200) return false;
  auto doc = md::read_mesh(res->body, md::MeshFormat::kGlb);
  if (!doc.ok() || doc.value().parts.size() != 1 || doc.value().parts[0].positions.size() != expected.size())
    return false;
  for (std::size_t i = 0; i < expected.size(); ++i)
    if ((doc.value().parts[0].positions[i] - expected[i].cast<float>().cast<double>()).cwiseAbs().maxCoeff() >
        0.0)
      return false;
  return true;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

}  // namespace

int main(int argc, char** argv) {
  md::reexec_with_huge_pages(argv);
  CLI::App app{"bounded load test of meshdenoise-server on loopback"};
  int jobs = 200, clients = 16, pollers = 4, followers = 4, workers = 2;
  app.add_option("--jobs", jobs, "job submissions")->check(CLI::Range(1, 100000));
  app.add_option("--clients", clients, "concurrent submitting clients")->check(CLI::Range(1, 256));
  app.add_option("--pollers", pollers, "clients polling job status")->check(CLI::Range(0, 256));
  app.add_option("--followers", followers, "clients following event streams")->check(CLI::Range(0, 256));
  app.add_option("--workers", workers, "server workers")->check(CLI::Range(1, 64));
  CLI11_PARSE(app, argc, argv);

  std::vector<std::string> inputs;
  std::vector<std::vector<md::Vec3>> expected;
  for (int s = 0; s < kDistinctMeshes; ++s) {
    inputs.push_back(md::test::noisy_octahedron_file(md::MeshFormat::kGlb, 3, 100 + s));
    const md::MeshDocument read =
        md::read_mesh(inputs.back(), md::MeshFormat::kGlb).value();  // as the server sees it
    md::RunControl one_thread;
    one_thread.threads = 1;
    expected.push_back(md::denoise_document(read, md::method_request("ntf").value(), one_thread)
                           .value()
                           .outputs[0]
                           .positions);
  }

  const auto data = md::test::make_temp_dir("load");
  md::test::ServerProcess server(data, {"--workers", std::to_string(workers)});
  if (!server.running()) {
    std::fprintf(stderr, "the server did not start:\n%s", server.log().c_str());
    return 1;
  }
  const int port = server.port();
  {  // warm-up, then the baseline
    Load warm;
    submitter(port, 16, inputs, warm);
    httplib::Client client("127.0.0.1", port);
    for (const auto& [id, _] : warm.accepted)
      client.Get(("/v1/jobs/" + id + "/events").c_str(), [](const char*, size_t) { return true; });
  }
  const long baseline_kb = rss_kb(server.pid());

  Load load;
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::thread> submitters, readers;
  for (int i = 0; i < clients; ++i)
    submitters.emplace_back(submitter, port, jobs, std::cref(inputs), std::ref(load));
  for (int i = 0; i < pollers; ++i) readers.emplace_back(poller, port, 1000u + i, std::ref(load));
  for (int i = 0; i < followers; ++i) readers.emplace_back(follower, port, 2000u + i, std::ref(load));
  for (std::thread& t : submitters) t.join();
  // Every accepted job must end; the pollers and followers go on meanwhile.
  httplib::Client client("127.0.0.1", port);
  int succeeded = 0, correct = 0;
  for (const auto& [id, input] : load.accepted) {
    for (int i = 0; i < 6000; ++i) {
      auto res = client.Get(("/v1/jobs/" + id).c_str());
      const std::string state =
          res && res->status == 200 ? json::parse(res->body)["state"].get<std::string>() : "";
      if (state != "queued" && state != "running") {
        succeeded += state == "succeeded";
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  load.finished = true;
  for (std::thread& t : readers) t.join();
  for (const auto& [id, input] : load.accepted) correct += result_is_correct(client, id, expected[input]);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const long after_kb = rss_kb(server.pid()), peak_kb = rss_kb(server.pid(), "VmHWM:");

  int server_errors = 0, backpressure = 0;
  std::printf("load: %d jobs from %d clients, %d pollers, %d event-stream followers, %d workers; %.2f s\n",
              jobs, clients, pollers, followers, workers, seconds);
  std::printf("answers:");
  for (const auto& [status, n] : load.statuses) {
    std::printf(" %d x %d", n, status);
    if (status == 503)
      backpressure += n;
    else if (status >= 500)
      server_errors += n;
  }
  std::printf("; no answer: %d\n", load.no_answer);
  std::printf("accepted %zu, succeeded %d, results equal to the core's %d; 503 backpressure answers %d\n",
              load.accepted.size(), succeeded, correct, backpressure);
  std::printf("event streams read to the end: %d (without the terminal event: %d)\n", load.streams_finished,
              load.streams_without_end);
  std::printf("status polls: %zu, p50 %.2f ms, p99 %.2f ms, max %.2f ms\n", load.poll_ms.size(),
              percentile(load.poll_ms, 0.50), percentile(load.poll_ms, 0.99), percentile(load.poll_ms, 1.0));
  std::printf("server memory: baseline %.1f MB, peak %.1f MB, after %.1f MB\n", baseline_kb / 1024.0,
              peak_kb / 1024.0, after_kb / 1024.0);
  // Back to baseline: within 16 MB (allocator caches, the job records kept in memory).
  const bool memory_back = after_kb - baseline_kb <= 16 * 1024;
  const bool ok = server_errors == 0 && load.no_answer == 0 &&
                  static_cast<int>(load.accepted.size()) == jobs && succeeded == jobs && correct == jobs &&
                  load.streams_without_end == 0 && memory_back;
  if (!ok) std::printf("FAILED%s\n", memory_back ? "" : ": memory did not come back to the baseline");
  server.stop();
  std::filesystem::remove_all(data);
  return ok ? 0 : 1;
}
