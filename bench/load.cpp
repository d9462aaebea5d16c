// Bounded load on the real server over loopback: JOBS jobs from CLIENTS concurrent clients, each
// submitting one (retrying on 503 backpressure), waiting for it and fetching its result, while
// pollers read job status and followers read event streams. Every job must end with the result
// the core gives for its input here (the same code, one thread per job: the same numbers), no
// answer may be a 5xx other than 503, and the servers' memory must come back to its baseline.
// Prints the counts, jobs per second, upload-to-result and status-poll latencies; exits 1 when a
// check fails. It starts and stops its own servers (and database) and stops by itself.
//   load [--jobs 200] [--clients 16] [--pollers 4] [--followers 4] [--workers 2]
//        [--replicas N]   N replicas sharing a PostgreSQL job store (a private server it starts,
//                         or --database-url); a client submits to one, polls the next and
//                         fetches from the third. Without it: one server, the disk store.
//        [--mesh FILE|octahedron:LEVELS]  one input instead of 8 small generated ones
// (md headers first: httplib.h's <resolv.h> breaks Eigen when included before it.)
#include "io/file_bytes.h"
#include "io/mesh_io.h"
#include "pipeline/denoise_document.h"
#include "postgres_server.h"
#include "server_process.h"
#include "util/process_settings.h"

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
  std::map<int, int> statuses;                             // HTTP status -> answers
  int no_answer = 0;                                       // transport errors
  std::vector<std::pair<std::string, int>> accepted;       // job id, which input
  std::vector<double> poll_ms, latency_s, outside_core_s;  // outside_core_s: latency minus the method's time
  int succeeded = 0, correct = 0;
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

// Closed loop: submit (to one replica), wait for the end (polling the next), fetch the result
// (from the third) and check it; the time from upload to result is the job's latency.
void client_loop(const std::vector<int>& ports, int jobs, const std::vector<std::string>& inputs,
                 const std::vector<std::vector<md::Vec3>>& expected, Load& load) {
  const std::size_t n = ports.size();
  for (int k = load.next++; k < jobs; k = load.next++) {
    httplib::Client submit("127.0.0.1", ports[k % n]), poll("127.0.0.1", ports[(k + 1) % n]),
        fetch("127.0.0.1", ports[(k + 2) % n]);
    submit.set_read_timeout(300);
    fetch.set_read_timeout(300);
    const int input = k % static_cast<int>(inputs.size());
    const auto t0 = std::chrono::steady_clock::now();
    std::string id;
    for (;;) {
      auto res = submit.Post("/v1/jobs", inputs[input], "model/gltf-binary");
      load.count(res);
      if (res && res->status == 503) {  // backpressure: wait as Retry-After asks (shortened), then again
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
        continue;
      }
      if (res && res->status == 202) id = json::parse(res->body)["id"].get<std::string>();
      break;
    }
    if (id.empty()) continue;
    {
      std::lock_guard<std::mutex> lock(load.mutex);
      load.accepted.emplace_back(id, input);
    }
    std::string state;
    double core_seconds = 0;  // the method's own time, as the job's statistics say
    for (int i = 0; i < 60000 && (state.empty() || state == "queued" || state == "running"); ++i) {
      if (i > 0) std::this_thread::sleep_for(std::chrono::milliseconds(10));
      auto res = poll.Get(("/v1/jobs/" + id).c_str());
      const json j = res && res->status == 200 ? json::parse(res->body) : json::object();
      state = j.value("state", "");
      if (state == "succeeded") core_seconds = j["statistics"]["seconds"].value("denoise", 0.0);
    }
    const bool correct = state == "succeeded" && result_is_correct(fetch, id, expected[input]);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::lock_guard<std::mutex> lock(load.mutex);
    load.succeeded += state == "succeeded";
    load.correct += correct;
    load.latency_s.push_back(seconds);
    load.outside_core_s.push_back(seconds - core_seconds);
  }
}

// Jobs run for the warm-up, waited for, not measured: 16 small ones, or two of a given mesh (the
// allocator's caches grow over the first of a larger mesh).
void warm_up(int port, const std::vector<std::string>& inputs) {
  httplib::Client client("127.0.0.1", port);
  client.set_read_timeout(300);
  const int jobs = inputs.size() == 1 ? 2 : 16;
  for (int k = 0; k < jobs; ++k) {
    auto res = client.Post("/v1/jobs", inputs[k % inputs.size()], "model/gltf-binary");
    if (!res || res->status != 202) continue;
    client.Get(("/v1/jobs/" + json::parse(res->body)["id"].get<std::string>() + "/events").c_str(),
               [](const char*, size_t) { return true; });
  }
}

void poller(const std::vector<int>& ports, unsigned seed, Load& load) {
  httplib::Client client("127.0.0.1", ports[seed % ports.size()]);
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

void follower(const std::vector<int>& ports, unsigned seed, Load& load) {
  httplib::Client client("127.0.0.1", ports[seed % ports.size()]);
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

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

// The inputs: 8 small generated meshes, one generated octahedron, or one file (sent as glb).
std::optional<std::vector<std::string>> make_inputs(const std::string& mesh) {
  std::vector<std::string> inputs;
  if (mesh.empty()) {
    for (int s = 0; s < kDistinctMeshes; ++s)
      inputs.push_back(md::test::noisy_octahedron_file(md::MeshFormat::kGlb, 3, 100 + s));
  } else if (mesh.rfind("octahedron:", 0) == 0) {
    inputs.push_back(md::test::noisy_octahedron_file(md::MeshFormat::kGlb, std::stoi(mesh.substr(11)), 100));
  } else {
    std::string bytes;
    const auto format = md::format_from_extension(mesh);
    if (!format || !md::read_file_bytes(mesh, bytes)) return std::nullopt;
    auto doc = md::read_mesh(bytes, *format);
    if (!doc.ok()) return std::nullopt;
    std::vector<md::PartOutput> plain;
    for (const auto& part : doc.value().parts) plain.push_back(md::unscored_output(part.positions));
    auto glb = md::write_mesh(doc.value(), plain, md::WriteOptions{});
    if (!glb.ok()) return std::nullopt;
    inputs.push_back(std::move(glb).value());
  }
  return inputs;
}

// The servers: one on the disk store, or `replicas` on one PostgreSQL database.
std::vector<std::unique_ptr<md::test::ServerProcess>> start_servers(int replicas, int workers,
                                                                    const std::string& database_url,
                                                                    const std::filesystem::path& data) {
  std::vector<std::unique_ptr<md::test::ServerProcess>> servers;
  std::vector<std::string> args = {"--workers", std::to_string(workers), "--queue-size", "1000"};
  if (replicas == 0) {
    servers.push_back(std::make_unique<md::test::ServerProcess>(data, args));
    return servers;
  }
  args.insert(args.end(), {"--database-url", database_url});
  for (int r = 0; r < replicas; ++r) {
    std::vector<std::string> a = args;
    a.insert(a.end(), {"--replica-id", "replica-" + std::to_string(r)});
    servers.push_back(std::make_unique<md::test::ServerProcess>(data / std::to_string(r), a));
  }
  return servers;
}

// What the run was asked for (the options).
struct RunShape {
  int jobs = 200, clients = 16, pollers = 4, followers = 4, workers = 2, replicas = 0;
};

// The servers' resident memory summed over them: before the load, its peak, and after it.
struct MemoryKb {
  long baseline_kb = 0, peak_kb = 0, after_kb = 0;
};

// The expected result of each input: the core's output for it with the default method, which the
// jobs run, read as the server reads it (the same code, one thread per job: the same numbers).
std::vector<std::vector<md::Vec3>> core_outputs(const std::vector<std::string>& inputs) {
  std::vector<std::vector<md::Vec3>> expected;
  for (const std::string& input : inputs) {
    const md::MeshDocument read = md::read_mesh(input, md::MeshFormat::kGlb).value();
    md::RunControl one_thread;
    one_thread.threads = 1;
    expected.push_back(
        md::denoise_document(read, md::method_request(md::default_method().name).value(), one_thread)
            .value()
            .outputs[0]
            .positions);
  }
  return expected;
}

// Prints the run's figures; true when every check held.
bool report(const Load& load, const RunShape& shape, double seconds, const MemoryKb& memory,
            std::size_t server_count) {
  const int jobs = shape.jobs;
  int server_errors = 0, backpressure = 0;
  std::printf(
      "load: %d jobs from %d clients, %d pollers, %d event-stream followers; %s, %d workers each; %.2f s\n",
      jobs, shape.clients, shape.pollers, shape.followers,
      shape.replicas == 0 ? "one server (disk store)"
                          : (std::to_string(shape.replicas) + " replicas on one PostgreSQL").c_str(),
      shape.workers, seconds);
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
              load.accepted.size(), load.succeeded, load.correct, backpressure);
  std::printf("throughput: %.2f jobs/s; upload to result: p50 %.3f s, p99 %.3f s\n", jobs / seconds,
              percentile(load.latency_s, 0.50), percentile(load.latency_s, 0.99));
  // What the service adds to the method (upload, store, queue, read, write, result): compute
  // noise on a shared machine mostly cancels out of it.
  std::printf("outside the method: p50 %.3f s, p99 %.3f s\n", percentile(load.outside_core_s, 0.50),
              percentile(load.outside_core_s, 0.99));
  std::printf("event streams read to the end: %d (without the terminal event: %d)\n", load.streams_finished,
              load.streams_without_end);
  std::printf("status polls: %zu, p50 %.2f ms, p99 %.2f ms, max %.2f ms\n", load.poll_ms.size(),
              percentile(load.poll_ms, 0.50), percentile(load.poll_ms, 0.99), percentile(load.poll_ms, 1.0));
  std::printf("server memory (all): baseline %.1f MB, peak %.1f MB, after %.1f MB\n",
              memory.baseline_kb / 1024.0, memory.peak_kb / 1024.0, memory.after_kb / 1024.0);
  // Back to baseline: within 16 MB per server (allocator caches, the job records kept in memory).
  const bool memory_back =
      memory.after_kb - memory.baseline_kb <= 16 * 1024 * static_cast<long>(server_count);
  const bool ok = server_errors == 0 && load.no_answer == 0 &&
                  static_cast<int>(load.accepted.size()) == jobs && load.succeeded == jobs &&
                  load.correct == jobs && load.streams_without_end == 0 && memory_back;
  if (!ok) std::printf("FAILED%s\n", memory_back ? "" : ": memory did not come back to the baseline");
  return ok;
}

}  // namespace

int main(int argc, char** argv) {
  md::reexec_with_process_settings(argv);
  CLI::App app{"bounded load test of meshdenoise-server on loopback"};
  RunShape shape;
  auto& [jobs, clients, pollers, followers, workers, replicas] = shape;
  std::string database_url, mesh;
  app.add_option("--jobs", jobs, "jobs")->check(CLI::Range(1, 100000));
  app.add_option("--clients", clients, "concurrent clients, each with one job at a time")
      ->check(CLI::Range(1, 256));
  app.add_option("--pollers", pollers, "clients polling job status")->check(CLI::Range(0, 256));
  app.add_option("--followers", followers, "clients following event streams")->check(CLI::Range(0, 256));
  app.add_option("--workers", workers, "workers per server")->check(CLI::Range(1, 64));
  app.add_option("--replicas", replicas, "replicas on one PostgreSQL store (0: one server, disk store)")
      ->check(CLI::Range(0, 16));
  app.add_option("--database-url", database_url,
                 "with --replicas: this database instead of a private server");
  app.add_option("--mesh", mesh, "one input: a mesh file, or octahedron:LEVELS (default: 8 small meshes)");
  CLI11_PARSE(app, argc, argv);

  const auto inputs = make_inputs(mesh);
  if (!inputs) {
    std::fprintf(stderr, "cannot read %s as a mesh\n", mesh.c_str());
    return 1;
  }
  const std::vector<std::vector<md::Vec3>> expected = core_outputs(*inputs);
  if (replicas > 0 && database_url.empty()) {
    md::test::PostgresServer& postgres = md::test::PostgresServer::shared(/*durable=*/true);
    if (!postgres.running()) {
      std::fprintf(stderr, "%s\n", postgres.error().c_str());
      return 1;
    }
    database_url = postgres.create_database();
  }

  const auto data = md::test::make_temp_dir("load");
  const auto servers = start_servers(replicas, workers, database_url, data);
  std::vector<int> ports;
  for (const auto& server : servers) {
    if (!server->running()) {
      std::fprintf(stderr, "a server did not start:\n%s", server->log().c_str());
      return 1;
    }
    ports.push_back(server->port());
  }
  for (int port : ports) warm_up(port, *inputs);
  long baseline_kb = 0;
  for (const auto& server : servers) baseline_kb += rss_kb(server->pid());

  Load load;
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::thread> submitters, readers;
  for (int i = 0; i < clients; ++i)
    submitters.emplace_back(client_loop, std::cref(ports), jobs, std::cref(*inputs), std::cref(expected),
                            std::ref(load));
  for (int i = 0; i < pollers; ++i) readers.emplace_back(poller, std::cref(ports), 1000u + i, std::ref(load));
  for (int i = 0; i < followers; ++i)
    readers.emplace_back(follower, std::cref(ports), 2000u + i, std::ref(load));
  for (std::thread& t : submitters) t.join();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  load.finished = true;
  for (std::thread& t : readers) t.join();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  long after_kb = 0, peak_kb = 0;
  for (const auto& server : servers) {
    after_kb += rss_kb(server->pid());
    peak_kb += rss_kb(server->pid(), "VmHWM:");
  }

  const bool ok = report(load, shape, seconds, {baseline_kb, peak_kb, after_kb}, servers.size());
  for (const auto& server : servers) server->stop();
  std::filesystem::remove_all(data);
  return ok ? 0 : 1;
}
