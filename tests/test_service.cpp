// The runner and the stores without HTTP: a core that throws or runs out of memory fails its own
// job and nothing else; the worker goes on with the next job. The disk store keeps its records
// across a restart, writes an outcome before it can be read, and runs a job that a restart cut
// off again; the event fan-out wakes a subscriber on its topic only.
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <thread>

#include "disk_job_store.h"
#include "helpers.h"
#include "io/file_bytes.h"
#include "job_runner.h"
#include "metrics.h"
#include "pg/pg_job_store.h"
#include "pg/pg_pool.h"
#include "postgres_server.h"
#include "server_process.h"

namespace mds {
namespace {

const char* kTriangleOff = "OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n1 1 0.1\n3 0 1 2\n3 1 3 2\n";

std::string add_job(JobStore& store) {
  NewJob job;
  job.input_format = md::MeshFormat::kOff;
  job.input = kTriangleOff;
  auto created = store.create(job);
  EXPECT_TRUE(created.ok()) << created.status().message();
  return created.ok() ? created.value().job.id : "";
}

JobRecord wait_terminal(JobStore& store, JobEvents& events, const std::string& id) {
  auto changes = events.subscribe(id);
  for (int i = 0; i < 100; ++i) {
    auto job = store.get(id);
    if (job.ok() && is_terminal(job.value().state)) return job.value();
    changes->wait(std::chrono::milliseconds(100));
  }
  ADD_FAILURE() << "job " << id << " did not finish";
  return {};
}

TEST(JobRunner, ACoreThatThrowsOrRunsOutOfMemoryFailsOnlyItsJob) {
  const auto dir = md::test::make_temp_dir("runner");
  LocalJobEvents events;
  DiskJobStore store({dir, std::chrono::seconds(3600)}, events);
  ASSERT_TRUE(store.open().ok());
  Metrics metrics;
  RunnerOptions options;
  options.workers = 1;  // one worker must survive both failures
  std::atomic<int> calls{0};
  options.process = [&](std::string input, const md::ProcessOptions& process, const md::RunControl& control) {
    switch (calls++) {
      case 0:
        throw std::bad_alloc();
      case 1:
        throw std::runtime_error("a bug in the core");
      case 2:
        throw 42;  // not even an exception type
      default:
        return md::process(std::move(input), process, control);
    }
  };
  JobRunner runner(options, store, events, metrics);
  const std::string oom = add_job(store), bug = add_job(store), odd = add_job(store), fine = add_job(store);
  runner.start();
  const JobRecord oom_job = wait_terminal(store, events, oom);
  EXPECT_EQ(oom_job.state, JobState::kFailed);
  ASSERT_TRUE(oom_job.error);
  EXPECT_EQ(oom_job.error->status, 507);
  EXPECT_NE(oom_job.error->detail.find("out of memory"), std::string::npos) << oom_job.error->detail;
  const JobRecord bug_job = wait_terminal(store, events, bug);
  EXPECT_EQ(bug_job.state, JobState::kFailed);
  ASSERT_TRUE(bug_job.error);
  EXPECT_EQ(bug_job.error->status, 500);
  EXPECT_NE(bug_job.error->detail.find("a bug in the core"), std::string::npos);
  const JobRecord odd_job = wait_terminal(store, events, odd);
  EXPECT_EQ(odd_job.state, JobState::kFailed);
  EXPECT_EQ(odd_job.error->status, 500);
  EXPECT_EQ(wait_terminal(store, events, fine).state, JobState::kSucceeded);
  EXPECT_TRUE(store.open_result(fine).ok());
  EXPECT_EQ(store.open_result(oom).status().code(), md::StatusCode::kNotFound);
  // The failures are recorded on disk too: a restart serves them as failed.
  DiskJobStore reopened({dir, std::chrono::seconds(3600)}, events);
  ASSERT_TRUE(reopened.open().ok());
  EXPECT_EQ(reopened.get(oom).value().state, JobState::kFailed);
  EXPECT_EQ(reopened.get(fine).value().state, JobState::kSucceeded);
  std::filesystem::remove_all(dir);
}

// A store that cannot be read at the moment (a database restarting) is not the job's fault: the
// job goes back to the queue, its attempt not counted, and runs once the store answers again.
TEST(JobRunner, AJobWhoseInputCannotBeReadNowGoesBackToTheQueue) {
  const auto dir = md::test::make_temp_dir("runner-unavailable");
  LocalJobEvents events;
  DiskJobStore store({dir, std::chrono::seconds(3600)}, events);
  ASSERT_TRUE(store.open().ok());
  Metrics metrics;
  RunnerOptions options;
  options.workers = 1;
  options.idle_poll = std::chrono::milliseconds(50);
  std::atomic<int> calls{0};
  options.process = [&](std::string input, const md::ProcessOptions& process,
                        const md::RunControl& control) -> md::StatusOr<md::ProcessResult> {
    if (calls++ == 0) return md::Unavailable("the database cannot be reached");
    return md::process(std::move(input), process, control);
  };
  JobRunner runner(options, store, events, metrics);
  const std::string id = add_job(store);
  runner.start();
  const JobRecord done = wait_terminal(store, events, id);
  EXPECT_EQ(done.state, JobState::kSucceeded);
  EXPECT_EQ(done.attempts, 1);
  EXPECT_EQ(calls.load(), 2);
  std::filesystem::remove_all(dir);
}

// A job claimed by a worker that never finished (the process was killed) is queued again when
// the store reopens, until it has had max_attempts runs; then it fails and says why.
TEST(DiskJobStore, AJobCutOffByARestartRunsAgainUntilItsLastAttempt) {
  const auto dir = md::test::make_temp_dir("disk-store");
  LocalJobEvents events;
  std::string id;
  for (int run = 1; run <= 3; ++run) {
    DiskJobStore store({dir, std::chrono::seconds(3600), 2}, events);
    ASSERT_TRUE(store.open().ok());
    if (run == 1) id = add_job(store);
    const JobRecord now = store.get(id).value();
    if (run == 3) {  // two runs cut off: failed
      EXPECT_EQ(now.state, JobState::kFailed);
      ASSERT_TRUE(now.error);
      EXPECT_NE(now.error->detail.find("interrupted"), std::string::npos) << now.error->detail;
      break;
    }
    EXPECT_EQ(now.state, JobState::kQueued);
    EXPECT_EQ(now.attempts, run - 1);
    auto claimed = store.claim("replica-a");
    ASSERT_TRUE(claimed.ok() && claimed.value());
    EXPECT_EQ(claimed.value()->attempts, run);
    EXPECT_EQ(claimed.value()->owner, "replica-a");
    // Another worker's view of it: not its job.
    JobRecord other = *claimed.value();
    other.owner = "replica-b";
    EXPECT_EQ(store.update(other).status().code(), md::StatusCode::kNotFound);
    EXPECT_EQ(store.heartbeat("replica-b", {id}).value().lost, std::vector<std::string>{id});
  }
  std::filesystem::remove_all(dir);
}

// What a GET reads of an outcome or a cancel is on disk already: a kill -9 the moment after a
// client saw "succeeded" or "cancelled" cannot bring the job back as queued. A reader polls the
// store while the jobs end and, each time it sees one ended, reads the record a restart would read.
TEST(DiskJobStore, AnEndAClientCanReadIsOnDiskBeforeItCanBeRead) {
  const auto dir = md::test::make_temp_dir("disk-store");
  LocalJobEvents events;
  DiskJobStore store({dir, std::chrono::seconds(3600)}, events);
  ASSERT_TRUE(store.open().ok());
  const auto state_on_disk = [&](const std::string& id) {
    std::string text;
    EXPECT_TRUE(md::read_file_bytes((dir / "jobs" / id / "job.json").string(), text));
    const auto record = record_from_json(nlohmann::json::parse(text, nullptr, false));
    return record ? std::string(state_name(record->state)) : std::string("unreadable");
  };
  const std::string result = "result bytes";
  for (int i = 0; i < 10; ++i) {
    const std::string ran = add_job(store), dropped = add_job(store);
    const JobRecord running = *store.claim("me").value();
    std::atomic<bool> done{false};
    std::vector<std::string> seen;  // "memory state / disk state" of each end the reader saw first
    std::thread reader([&] {
      bool ran_ended = false, dropped_ended = false;
      while (!(ran_ended && dropped_ended) && !done) {
        for (auto [id, ended] : {std::pair{&ran, &ran_ended}, std::pair{&dropped, &dropped_ended}}) {
          const JobRecord now = store.get(*id).value();
          if (*ended || !is_terminal(now.state)) continue;
          *ended = true;
          seen.push_back(std::string(state_name(now.state)) + " / " + state_on_disk(*id));
        }
      }
    });
    EXPECT_EQ(store.cancel(dropped).value().state, JobState::kCancelled);
    JobRecord succeeded = running;
    succeeded.state = JobState::kSucceeded;
    EXPECT_TRUE(store.finish(succeeded, &result).ok());  // not ASSERT: the reader must be joined
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    done = true;
    reader.join();
    EXPECT_EQ(seen.size(), 2u);
    for (const std::string& pair : seen)
      EXPECT_TRUE(pair == "succeeded / succeeded" || pair == "cancelled / cancelled") << pair;
  }
  std::filesystem::remove_all(dir);
}

// Both stores behind the one interface: the disk store in a temporary folder, the PostgreSQL
// store in a fresh database of the test server (with small chunks, so blobs take several).
class StoreTest : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    if (GetParam() == "disk") {
      dir_ = md::test::make_temp_dir("store");
      auto disk = std::make_unique<DiskJobStore>(DiskStoreOptions{dir_, std::chrono::seconds(3600)}, events_);
      ASSERT_TRUE(disk->open().ok());
      store_ = std::move(disk);
      return;
    }
    md::test::PostgresServer& postgres = md::test::PostgresServer::shared();
    ASSERT_TRUE(postgres.running()) << postgres.error();
    const std::string url = postgres.create_database();
    ASSERT_FALSE(url.empty());
    pool_ = std::make_unique<PgPool>(url, 4);
    const md::Status migrated = migrate_schema(*pool_);
    ASSERT_TRUE(migrated.ok()) << migrated.message();
    PgStoreOptions options;
    options.chunk_bytes = 1000;
    options.lease = std::chrono::seconds(1);
    options.max_attempts = 2;
    store_ = std::make_unique<PgJobStore>(options, *pool_);
  }
  void TearDown() override {
    store_.reset();
    pool_.reset();
    if (!dir_.empty()) std::filesystem::remove_all(dir_);
  }
  NewJob new_job(std::string_view input = kTriangleOff) const {
    NewJob job;
    job.input_format = md::MeshFormat::kOff;
    job.input = input;
    return job;
  }

  LocalJobEvents events_;
  std::filesystem::path dir_;
  std::unique_ptr<PgPool> pool_;
  std::unique_ptr<JobStore> store_;
};

// Cancelling a running job asks its worker (through the heartbeat) to stop; a queued one is
// cancelled at once, and the queue's bound refuses a submission beyond it.
TEST_P(StoreTest, CancelAndTheQueueBound) {
  JobStore& store = *store_;
  NewJob job = new_job();
  job.queue_capacity = 2;
  const std::string first = store.create(job).value().job.id;
  const std::string second = store.create(job).value().job.id;
  EXPECT_EQ(store.create(job).status().code(), md::StatusCode::kUnavailable);
  EXPECT_EQ(store.get(second).value().queue_position, 1);
  const JobRecord running = *store.claim("me").value();
  EXPECT_EQ(running.id, first);
  EXPECT_EQ(store.get(second).value().queue_position, 0);
  EXPECT_EQ(store.cancel(second).value().state, JobState::kCancelled);
  const JobRecord asked = store.cancel(first).value();
  EXPECT_EQ(asked.state, JobState::kRunning);
  EXPECT_TRUE(asked.cancel_requested);
  EXPECT_EQ(store.heartbeat("me", {first}).value().cancel, std::vector<std::string>{first});
  EXPECT_TRUE(store.update(running).value());  // the worker's next progress write learns it too
  // A run that got to its end after the DELETE was answered still ends cancelled, without a result.
  JobRecord succeeded = running;
  succeeded.state = JobState::kSucceeded;
  const std::string result = "result bytes";
  ASSERT_TRUE(store.finish(succeeded, &result).ok());
  EXPECT_EQ(store.get(first).value().state, JobState::kCancelled);
  EXPECT_EQ(store.open_result(first).status().code(), md::StatusCode::kNotFound);
  EXPECT_EQ(store.finish(succeeded, nullptr).code(), md::StatusCode::kNotFound);  // once only
  EXPECT_EQ(store.count_by_state().value()[JobState::kCancelled], 2u);
}

// Input and result whole through the store (several chunks in PostgreSQL), the result read in
// pieces that straddle chunks, and still readable to the end after its job is deleted.
TEST_P(StoreTest, BytesComeBackWholeAndADeletedResultFinishesItsDownload) {
  JobStore& store = *store_;
  std::string input(10'500, '\0'), result(7'321, '\0');
  for (std::size_t i = 0; i < input.size(); ++i) input[i] = static_cast<char>(i * 7 + 3);
  for (std::size_t i = 0; i < result.size(); ++i) result[i] = static_cast<char>(i * 13 + 1);
  const std::string id = store.create(new_job(input)).value().job.id;
  EXPECT_EQ(store.read_input(id).value(), input);
  const JobRecord running = *store.claim("me").value();
  EXPECT_EQ(store.open_result(id).status().code(), md::StatusCode::kNotFound);  // not before it succeeded
  JobRecord done = running;
  done.state = JobState::kSucceeded;
  ASSERT_TRUE(store.finish(done, &result).ok());
  EXPECT_EQ(store.get(id).value().result_bytes, result.size());
  auto source = store.open_result(id);
  ASSERT_TRUE(source.ok()) << source.status().message();
  ASSERT_EQ(source.value()->size(), result.size());
  std::string read;
  ASSERT_TRUE(source.value()->read(0, 777, read));
  ASSERT_TRUE(store.remove(id).ok());
  EXPECT_EQ(store.get(id).status().code(), md::StatusCode::kNotFound);
  for (std::size_t offset = read.size(); offset < result.size(); offset = read.size())
    ASSERT_TRUE(source.value()->read(offset, std::min<std::size_t>(1500, result.size() - offset), read));
  EXPECT_EQ(read, result);
  EXPECT_EQ(store.remove(id).code(), md::StatusCode::kNotFound);
}

INSTANTIATE_TEST_SUITE_P(BothStores, StoreTest, ::testing::Values("disk", "postgres"),
                         [](const auto& info) { return info.param; });

// A worker that stops renewing its lease (killed, frozen, cut off): the next heartbeat of any
// worker queues the job again, and after max_attempts runs fails it with the reason. The worker
// that lost it can no longer update or finish it.
TEST(PgJobStore, AJobWhoseLeaseRunsOutRunsAgainUntilItsLastAttempt) {
  md::test::PostgresServer& postgres = md::test::PostgresServer::shared();
  ASSERT_TRUE(postgres.running()) << postgres.error();
  PgPool pool(postgres.create_database(), 2);
  ASSERT_TRUE(migrate_schema(pool).ok());
  PgStoreOptions options;
  options.lease = std::chrono::seconds(1);
  options.max_attempts = 2;
  PgJobStore store(options, pool);
  NewJob job;
  job.input_format = md::MeshFormat::kOff;
  job.input = kTriangleOff;
  const std::string id = store.create(job).value().job.id;
  for (int attempt = 1; attempt <= 2; ++attempt) {
    const JobRecord lost = *store.claim("frozen").value();
    EXPECT_EQ(lost.attempts, attempt);
    std::this_thread::sleep_for(std::chrono::milliseconds(1300));
    const Heartbeat beat = store.heartbeat("other", {}).value();  // any replica's sweep
    EXPECT_EQ(store.update(lost).status().code(), md::StatusCode::kNotFound);
    EXPECT_EQ(store.finish(lost, nullptr).code(), md::StatusCode::kNotFound);
    EXPECT_EQ(store.heartbeat("frozen", {id}).value().lost, std::vector<std::string>{id});
    const JobRecord now = store.get(id).value();
    if (attempt == 1) {
      EXPECT_EQ(now.state, JobState::kQueued);
    } else {
      EXPECT_EQ(now.state, JobState::kFailed);
      ASSERT_TRUE(now.error);
      EXPECT_NE(now.error->detail.find("interrupted"), std::string::npos) << now.error->detail;
    }
  }
}

// A subscriber wakes as soon as its topic is announced, or on wake_all(), and otherwise after its
// timeout; an announcement made before its wait is not lost, one of another topic does not wake it.
TEST(LocalJobEvents, ASubscriberWakesOnItsTopicOrOnShutdownAndOtherwiseTimesOut) {
  LocalJobEvents events;
  auto waited = [&](JobSubscription& sub, std::chrono::milliseconds timeout,
                    const std::function<void()>& meanwhile) {
    const auto start = std::chrono::steady_clock::now();
    std::thread other([&] {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      meanwhile();
    });
    const bool woke = sub.wait(timeout);
    other.join();
    return std::make_pair(woke,
                          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  };
  auto sub = events.subscribe("job-a");
  const auto changed = waited(*sub, std::chrono::seconds(5), [&] { events.publish("job-a"); });
  EXPECT_TRUE(changed.first);
  EXPECT_LT(changed.second, 2.0);
  const auto woken = waited(*sub, std::chrono::seconds(5), [&] { events.wake_all(); });
  EXPECT_TRUE(woken.first);
  EXPECT_LT(woken.second, 2.0);
  const auto other_topic = waited(*sub, std::chrono::milliseconds(300), [&] { events.publish("job-b"); });
  EXPECT_FALSE(other_topic.first);
  EXPECT_GE(other_topic.second, 0.29);
  events.publish("job-a");
  EXPECT_TRUE(sub->wait(std::chrono::seconds(5)));  // announced before the wait: not lost
}

}  // namespace
}  // namespace mds
