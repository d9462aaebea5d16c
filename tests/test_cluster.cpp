// Replicas of the server sharing one PostgreSQL job store (a private server the test starts):
// any replica serves any job; a job whose replica is killed is finished by another; cancel and
// delete reach across replicas; a database restart loses no job; concurrent clients over three
// replicas all get exact results; idempotency keys hold across the cluster; replicas starting
// together migrate the schema once; retention deletes each job once; the queue bound is the
// cluster's.
// (md headers first: httplib.h's <resolv.h> breaks Eigen when included before it.)
#include "helpers.h"
#include "io/mesh_io.h"
#include "postgres_server.h"
#include "server_process.h"

#include <gtest/gtest.h>
#include <httplib.h>
#include <nlohmann/json.hpp>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <map>
#include <memory>
#include <mutex>
#include <thread>

namespace md {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using test::SteadyClock;

json json_of(const httplib::Result& r) {
  if (!r) return json::object();
  json j = json::parse(r->body, nullptr, false);
  return j.is_discarded() ? json::object() : j;
}

class Cluster : public ::testing::Test {
 protected:
  void SetUp() override {
    signal(SIGPIPE, SIG_IGN);
    test::PostgresServer& postgres = test::PostgresServer::shared();
    ASSERT_TRUE(postgres.running()) << postgres.error();
    url_ = postgres.create_database();
    ASSERT_FALSE(url_.empty()) << "cannot create a test database";
    dir_ = test::make_temp_dir("cluster");
  }
  void TearDown() override {
    test::PostgresServer& postgres = test::PostgresServer::shared();
    if (!postgres.running()) postgres.start();  // a test that stopped it and failed midway
    for (std::size_t i = 0; i < replicas_.size(); ++i)
      if (HasFailure() && replicas_[i])
        std::printf("--- replica %zu log ---\n%s", i, replicas_[i]->log().c_str());
    replicas_.clear();
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  // Starts `n` replicas on the test database, all at once (they migrate the schema together).
  void start_replicas(int n, std::vector<std::string> args = {}) {
    const std::size_t first = replicas_.size();
    replicas_.resize(first + n);
    std::vector<std::thread> starting;
    for (std::size_t i = first; i < first + n; ++i)
      starting.emplace_back([&, i] {
        std::vector<std::string> a = args;
        a.insert(a.end(), {"--database-url", url_, "--replica-id", "replica-" + std::to_string(i)});
        const fs::path data = dir_ / ("data" + std::to_string(i));
        fs::create_directories(data);
        replicas_[i] = std::make_unique<test::ServerProcess>(data, a);
      });
    for (std::thread& t : starting) t.join();
    for (std::size_t i = first; i < first + n; ++i)
      ASSERT_TRUE(replicas_[i]->running()) << replicas_[i]->log();
  }
  std::unique_ptr<httplib::Client> client(std::size_t replica) const {
    auto c = std::make_unique<httplib::Client>("127.0.0.1", replicas_[replica]->port());
    c->set_read_timeout(60);
    return c;
  }
  json submit(std::size_t replica, const std::string& mesh, const std::string& query = "") const {
    auto res = client(replica)->Post(("/v1/jobs" + query).c_str(), mesh, "model/gltf-binary");
    EXPECT_TRUE(res && res->status == 202) << (res ? res->body : "no response");
    return json_of(res);
  }
  json job(std::size_t replica, const std::string& id) const {
    return json_of(client(replica)->Get(("/v1/jobs/" + id).c_str()));
  }
  // Polls `replica` until the job is finished; a 503 meanwhile (the database restarting) is waited out.
  json wait_done(std::size_t replica, const std::string& id, double max_seconds = 120) const {
    const auto start = SteadyClock::now();
    auto c = client(replica);
    while (test::seconds_since(start) < max_seconds) {
      auto res = c->Get(("/v1/jobs/" + id).c_str());
      if (res && res->status == 200) {
        const json j = json_of(res);
        if (j["state"] != "queued" && j["state"] != "running") return j;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    ADD_FAILURE() << "job " << id << " did not finish on replica " << replica;
    return json::object();
  }
  std::string result(std::size_t replica, const std::string& id) const {
    auto res = client(replica)->Get(("/v1/jobs/" + id + "/result").c_str());
    EXPECT_TRUE(res && res->status == 200) << (res ? res->body : "no response");
    return res ? res->body : "";
  }
  // What the CLI writes for `mesh` with `flags`: the single-node result a cluster must equal.
  std::string cli_output(const std::string& mesh, const std::string& flags) const {
    const fs::path in = dir_ / "cli_in.glb", out = dir_ / "cli_out.glb";
    test::write_file(in, mesh);
    EXPECT_EQ(test::run_command((test::bin_dir() / "meshdenoise").string() + " -q " + flags + " " +
                                in.string() + " " + out.string()),
              0);
    return test::read_file(out);
  }
  std::size_t replica_named(const std::string& id) const {
    for (std::size_t i = 0; i < replicas_.size(); ++i)
      if (id == "replica-" + std::to_string(i)) return i;
    ADD_FAILURE() << "no replica " << id;
    return 0;
  }
  // Polls until the job runs (and, with `min_iteration`, has announced that iteration);
  // returns the replica that runs it.
  std::size_t wait_running(std::size_t replica, const std::string& id, int min_iteration = 0) const {
    for (int i = 0; i < 1000; ++i) {
      const json j = job(replica, id);
      if (j["state"] == "running" && j.value("iteration", 0) >= min_iteration)
        return replica_named(j.value("replica", ""));
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    ADD_FAILURE() << "job " << id << " never ran";
    return 0;
  }

  std::string url_;
  fs::path dir_;
  std::vector<std::unique_ptr<test::ServerProcess>> replicas_;
};

// Submit to A, follow the events on C, poll B, fetch the result from B and A: the CLI's bytes.
TEST_F(Cluster, AnyReplicaServesAJobThatAnotherRuns) {
  ASSERT_NO_FATAL_FAILURE(start_replicas(3, {"--workers", "1"}));
  const std::string mesh = test::noisy_octahedron_file(MeshFormat::kGlb, 5);
  const json submitted = submit(0, mesh, "?iterations=40");
  const std::string id = submitted["id"];
  std::string events;
  SteadyClock::time_point terminal_event{};
  std::thread follower([&] {
    client(2)->Get(("/v1/jobs/" + id + "/events").c_str(), [&](const char* data, size_t n) {
      events.append(data, n);
      if (events.find("event: succeeded") != std::string::npos && terminal_event == SteadyClock::time_point{})
        terminal_event = SteadyClock::now();
      return true;
    });
  });
  const json done = wait_done(1, id);
  const auto polled = SteadyClock::now();
  follower.join();
  ASSERT_EQ(done["state"], "succeeded") << done;
  EXPECT_NE(events.find("event: progress"), std::string::npos) << events;
  ASSERT_NE(terminal_event, SteadyClock::time_point{}) << events;
  // Replica C heard of the end through the database; a poll every 20 ms on B is the reference.
  const double lag = std::chrono::duration<double>(terminal_event - polled).count();
  std::printf("events on another replica: terminal event %+.3f s after a 20 ms poll saw it\n", lag);
  EXPECT_LT(lag, 1.0);
  const std::string expected = cli_output(mesh, "--iterations 40");
  EXPECT_TRUE(result(1, id) == expected) << "replica B's result differs from the CLI's output";
  EXPECT_TRUE(result(0, id) == expected) << "replica A's result differs from the CLI's output";
  // The jobs list of any replica is the cluster's.
  EXPECT_EQ(json_of(client(2)->Get("/v1/jobs"))["jobs"][0]["id"], id);
  // Each replica names itself in /metrics, and counts the cluster's jobs.
  for (std::size_t i = 0; i < 3; ++i) {
    const std::string metrics = client(i)->Get("/metrics")->body;
    EXPECT_NE(metrics.find("meshdenoise_replica_info{replica=\"replica-" + std::to_string(i) + "\"} 1"),
              std::string::npos);
    EXPECT_NE(metrics.find("meshdenoise_jobs{state=\"succeeded\"} 1"), std::string::npos) << metrics;
  }
}

// kill -9 of the replica running a job: after its lease, another replica runs it again from
// the stored input, and its result is the CLI's.
TEST_F(Cluster, AJobOfAKilledReplicaIsFinishedByAnother) {
  ASSERT_NO_FATAL_FAILURE(start_replicas(2, {"--workers", "1", "--lease-seconds", "2"}));
  // Long enough (1000 iterations of 8k faces, over a second on a fast machine) that the kill,
  // sent as soon as the job announces its first iteration, always lands mid-run.
  const std::string mesh = test::noisy_octahedron_file(MeshFormat::kGlb, 5, 3);
  const json submitted = submit(0, mesh, test::fixed_length_query(1000));
  const std::string id = submitted["id"];
  const std::size_t runner = wait_running(0, id, 1), other = 1 - runner;
  const auto killed = SteadyClock::now();
  replicas_[runner]->stop(SIGKILL);
  const json done = wait_done(other, id);
  std::printf("killed replica-%zu mid-run: replica-%zu finished the job %.2f s later (lease 2 s)\n", runner,
              other, test::seconds_since(killed));
  ASSERT_EQ(done["state"], "succeeded") << done;
  EXPECT_EQ(done["attempts"], 2) << done;
  EXPECT_TRUE(result(other, id) == cli_output(mesh, "--method ntf --iterations 1000"))
      << "the re-run's result differs from the CLI's output";
}

// DELETE on a replica that does not run the job stops it on the one that does; a DELETE while
// another replica streams the result leaves that download whole.
TEST_F(Cluster, CancelAndDeleteReachAcrossReplicas) {
  ASSERT_NO_FATAL_FAILURE(start_replicas(2, {"--workers", "1"}));
  const std::string long_mesh = test::noisy_octahedron_file(MeshFormat::kGlb, 6, 5);
  const std::string id = submit(0, long_mesh, test::fixed_length_query(1000))["id"];
  const std::size_t runner = wait_running(0, id), other = 1 - runner;
  const auto asked = SteadyClock::now();
  EXPECT_EQ(client(other)->Delete(("/v1/jobs/" + id).c_str())->status, 202);
  const json cancelled = wait_done(other, id);
  const double took = test::seconds_since(asked);
  std::printf("cancel on replica-%zu of a job running on replica-%zu: cancelled after %.3f s\n", other,
              runner, took);
  EXPECT_EQ(cancelled["state"], "cancelled") << cancelled;
  EXPECT_LT(took, 3.0);

  const std::string mesh = test::noisy_octahedron_file(MeshFormat::kGlb, 6);
  const std::string done_id = submit(runner, mesh, "?iterations=5")["id"];
  ASSERT_EQ(wait_done(other, done_id)["state"], "succeeded");
  const std::string whole = result(runner, done_id);
  ASSERT_GT(whole.size(), 512u << 10) << "the result must take several reads";
  std::string streamed;
  bool deleted = false;
  auto res =
      client(runner)->Get(("/v1/jobs/" + done_id + "/result").c_str(), [&](const char* data, size_t n) {
        streamed.append(data, n);
        if (!deleted) {  // after the first piece: deleted on the other replica, then read on slowly
          deleted = client(other)->Delete(("/v1/jobs/" + done_id).c_str())->status == 204;
          std::this_thread::sleep_for(std::chrono::milliseconds(50));
        }
        return true;
      });
  ASSERT_TRUE(res);
  EXPECT_TRUE(deleted);
  EXPECT_EQ(res->status, 200);
  EXPECT_TRUE(streamed == whole) << "the download under way was cut by the DELETE: " << streamed.size()
                                 << " of " << whole.size() << " bytes";
  EXPECT_EQ(client(runner)->Get(("/v1/jobs/" + done_id).c_str())->status, 404);
}

// PostgreSQL stopped for 10 s in the middle of 20 jobs: every replica reports not ready (503)
// and refuses submissions with Retry-After meanwhile, none crashes, and every job ends
// succeeded with the right bytes, each counted once.
TEST_F(Cluster, ADatabaseRestartLosesNoJob) {
  ASSERT_NO_FATAL_FAILURE(start_replicas(3, {"--workers", "1"}));
  const std::string mesh = test::noisy_octahedron_file(MeshFormat::kGlb, 5, 7);
  constexpr int kJobs = 12;  // four for each replica's one worker: some run, most wait
  std::vector<std::string> ids;
  for (int i = 0; i < kJobs; ++i) ids.push_back(submit(i % 3, mesh, test::fixed_length_query(150))["id"]);
  ASSERT_EQ(job(0, ids.back())["state"], "queued") << "the jobs must outlast the submissions";
  test::PostgresServer& postgres = test::PostgresServer::shared();
  ASSERT_TRUE(postgres.stop());
  const auto stopped = SteadyClock::now();
  std::vector<int> not_ready(3, 0), refused(3, 0);
  while (test::seconds_since(stopped) < 10) {
    for (std::size_t r = 0; r < 3; ++r) {
      auto c = client(r);
      c->set_read_timeout(5);
      auto ready = c->Get("/readyz");
      not_ready[r] += ready && ready->status == 503;
      auto post = c->Post("/v1/jobs", mesh, "model/gltf-binary");
      refused[r] += post && post->status == 503 && !post->get_header_value("Retry-After").empty();
      EXPECT_TRUE(c->Get("/healthz")) << "replica " << r << " stopped answering";
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  ASSERT_TRUE(postgres.start());
  for (std::size_t r = 0; r < 3; ++r) {
    EXPECT_GT(not_ready[r], 0) << "replica " << r << " said ready without its database";
    EXPECT_GT(refused[r], 0) << "replica " << r << " took a submission without its database";
  }
  const std::string expected = cli_output(mesh, "--method ntf --iterations 150");
  for (std::size_t i = 0; i < ids.size(); ++i) {
    const json done = wait_done(i % 3, ids[i]);
    EXPECT_EQ(done["state"], "succeeded") << done;
    EXPECT_TRUE(result((i + 1) % 3, ids[i]) == expected) << "job " << i << " has the wrong bytes";
  }
  long counted = 0;
  for (std::size_t r = 0; r < 3; ++r) {
    EXPECT_EQ(kill(replicas_[r]->pid(), 0), 0) << "replica " << r << " is gone";
    const std::string metrics = client(r)->Get("/metrics")->body;
    const std::string counter = "meshdenoise_jobs_finished_total{state=\"succeeded\"} ";
    counted += std::stol(metrics.substr(metrics.find(counter) + counter.size()));
    const std::string all = "meshdenoise_jobs{state=\"succeeded\"} " + std::to_string(kJobs) + "\n";
    EXPECT_NE(metrics.find(all), std::string::npos) << metrics;
  }
  EXPECT_EQ(counted, kJobs) << "a job was counted twice (or not at all) across the replicas";
}

// 200 jobs from 16 clients, each submitted to one replica, polled on the next and fetched from
// the third: every result exactly the CLI's for its input.
TEST_F(Cluster, SixteenClientsOverThreeReplicasAllGetExactResults) {
  ASSERT_NO_FATAL_FAILURE(start_replicas(3, {"--workers", "1", "--queue-size", "256"}));
  std::vector<std::string> meshes, expected;
  for (uint32_t seed = 1; seed <= 4; ++seed) {
    meshes.push_back(test::noisy_octahedron_file(MeshFormat::kGlb, 3, seed));
    expected.push_back(cli_output(meshes.back(), "--iterations 10"));
  }
  std::atomic<int> next{0}, exact{0};
  std::mutex failures_mutex;
  std::vector<std::string> failures;
  std::vector<std::thread> clients;
  for (int c = 0; c < 16; ++c)
    clients.emplace_back([&] {
      for (int n = next++; n < 200; n = next++) {
        const std::size_t a = n % 3;
        auto res = client(a)->Post("/v1/jobs?iterations=10", meshes[n % 4], "model/gltf-binary");
        const json submitted = json_of(res);
        std::string why;
        if (!res || res->status != 202) {
          why = "submission refused: " + (res ? res->body : "no response");
        } else if (const json done = wait_done((a + 1) % 3, submitted["id"]); done["state"] != "succeeded") {
          why = "ended " + done.dump();
        } else {
          auto got = client((a + 2) % 3)
                         ->Get(("/v1/jobs/" + submitted["id"].get<std::string>() + "/result").c_str());
          if (got && got->status == 200 && got->body == expected[n % 4])
            ++exact;
          else
            why = "wrong result bytes";
        }
        if (!why.empty()) {
          std::lock_guard<std::mutex> lock(failures_mutex);
          failures.push_back("job " + std::to_string(n) + ": " + why);
        }
      }
    });
  for (std::thread& t : clients) t.join();
  EXPECT_EQ(exact.load(), 200);
  for (std::size_t i = 0; i < std::min<std::size_t>(failures.size(), 5); ++i) ADD_FAILURE() << failures[i];
}

// One Idempotency-Key across the cluster: retries racing to all three replicas make one job; the
// key with another body is refused (422) on any of them.
TEST_F(Cluster, AnIdempotencyKeyMakesOneJobInTheWholeCluster) {
  ASSERT_NO_FATAL_FAILURE(start_replicas(3, {"--workers", "1"}));
  const std::string mesh = test::noisy_octahedron_file(MeshFormat::kGlb);
  std::vector<int> statuses(9);
  std::vector<std::string> ids(9);
  std::vector<std::thread> racers;
  for (int i = 0; i < 9; ++i)
    racers.emplace_back([&, i] {
      auto res = client(i % 3)->Post("/v1/jobs", {{"Idempotency-Key", "scan-7"}}, mesh, "model/gltf-binary");
      statuses[i] = res ? res->status : -1;
      ids[i] = json_of(res).value("id", "");
    });
  for (std::thread& t : racers) t.join();
  EXPECT_EQ(std::count(statuses.begin(), statuses.end(), 202), 1);
  EXPECT_EQ(std::count(statuses.begin(), statuses.end(), 200), 8);
  EXPECT_EQ(std::count(ids.begin(), ids.end(), ids[0]), 9);
  auto other =
      client(2)->Post("/v1/jobs?iterations=3", {{"Idempotency-Key", "scan-7"}}, mesh, "model/gltf-binary");
  ASSERT_TRUE(other);
  EXPECT_EQ(other->status, 422) << other->body;
  EXPECT_EQ(wait_done(1, ids[0])["state"], "succeeded");
}

// --queue-size bounds the cluster's queue: with it full, every replica refuses (503 with
// Retry-After) and reports not ready, whichever replica the jobs were queued on.
TEST_F(Cluster, TheQueueBoundIsTheClusters) {
  ASSERT_NO_FATAL_FAILURE(start_replicas(2, {"--workers", "1", "--queue-size", "2"}));
  const std::string mesh = test::noisy_octahedron_file(MeshFormat::kGlb, 6, 5);
  std::vector<std::string> ids;
  for (int i = 0; i < 2; ++i) ids.push_back(submit(i, mesh, test::fixed_length_query(1000))["id"]);
  for (const std::string& id : ids) wait_running(0, id);  // one on each replica
  for (int i = 0; i < 2; ++i)
    ids.push_back(submit(0, mesh, test::fixed_length_query(1000))["id"]);  // both on A's side
  for (std::size_t r = 0; r < 2; ++r) {
    auto refused = client(r)->Post("/v1/jobs", mesh, "model/gltf-binary");
    ASSERT_TRUE(refused);
    EXPECT_EQ(refused->status, 503) << "replica " << r << ": " << refused->body;
    EXPECT_NE(refused->body.find("queue is full"), std::string::npos) << refused->body;
    EXPECT_FALSE(refused->get_header_value("Retry-After").empty());
    EXPECT_EQ(client(r)->Get("/readyz")->status, 503) << "replica " << r;
  }
  for (const std::string& id : ids) client(1)->Delete(("/v1/jobs/" + id).c_str());
  for (const std::string& id : ids) EXPECT_EQ(wait_done(0, id)["state"], "cancelled");
}

// Retention runs on every replica; each finished job is deleted by one of them, once.
TEST_F(Cluster, RetentionOnEveryReplicaDeletesEachJobOnce) {
  ASSERT_NO_FATAL_FAILURE(start_replicas(3, {"--workers", "1", "--retention", "2"}));
  const std::string mesh = test::noisy_octahedron_file(MeshFormat::kGlb);
  std::vector<std::string> ids;
  for (int i = 0; i < 6; ++i) ids.push_back(submit(i % 3, mesh, "?iterations=3")["id"]);
  for (const std::string& id : ids) ASSERT_EQ(wait_done(0, id)["state"], "succeeded");
  int gone = 0;
  for (int i = 0; i < 100 && gone < 6; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    gone = 0;
    for (const std::string& id : ids) gone += client(i % 3)->Get(("/v1/jobs/" + id).c_str())->status == 404;
  }
  EXPECT_EQ(gone, 6);
  long removed = 0;
  const std::string line = "retention: removed ";
  for (const auto& replica : replicas_) {
    const std::string log = replica->log();
    for (std::size_t at = log.find(line); at != std::string::npos; at = log.find(line, at + 1))
      removed += std::stol(log.substr(at + line.size()));
  }
  EXPECT_EQ(removed, 6) << "the replicas' sweeps removed " << removed << " jobs in all, for 6 jobs";
}

// Replicas that start together on an empty database: one migrates, the others wait for it; the
// schema is at its version once.
TEST_F(Cluster, ReplicasStartingTogetherMigrateTheSchemaOnce) {
  ASSERT_NO_FATAL_FAILURE(start_replicas(3));
  std::string versions;
  ASSERT_EQ(test::PostgresServer::shared().query(
                url_, "SELECT count(*), max(version) FROM meshdenoise_schema", &versions),
            0)
      << versions;
  EXPECT_EQ(versions, "1|1\n");
  for (std::size_t r = 0; r < 3; ++r) EXPECT_EQ(client(r)->Get("/readyz")->status, 200);
}

}  // namespace
}  // namespace md
