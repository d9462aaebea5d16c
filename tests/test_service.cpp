// The job queue and store without HTTP: a core that throws or runs out of memory fails its own
// job and nothing else; the worker goes on with the next job.
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <thread>

#include "helpers.h"
#include "job_queue.h"
#include "job_store.h"
#include "metrics.h"
#include "server_process.h"

namespace mds {
namespace {

const char* kTriangleOff = "OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n1 1 0.1\n3 0 1 2\n3 1 3 2\n";

std::shared_ptr<Job> add_job(JobStore& store, JobQueue& queue) {
  auto created = store.create(JobParams{}, md::MeshFormat::kOff, kTriangleOff);
  EXPECT_TRUE(created.ok()) << created.status().message();
  auto job = created.value().job;
  EXPECT_TRUE(queue.submit(job));
  return job;
}

JobState wait_terminal(JobEvents& events, const Job& job) {
  uint64_t seen = ~uint64_t{0};
  for (int i = 0; i < 100; ++i) {
    seen = events.wait(job, seen, std::chrono::milliseconds(100));
    std::lock_guard<std::mutex> lock(job.mutex);
    if (is_terminal(job.state)) return job.state;
  }
  ADD_FAILURE() << "job " << job.id << " did not finish";
  return JobState::kRunning;
}

TEST(JobQueue, ACoreThatThrowsOrRunsOutOfMemoryFailsOnlyItsJob) {
  const auto dir = md::test::make_temp_dir("queue");
  JobStore store({dir, std::chrono::seconds(3600)});
  ASSERT_TRUE(store.open().ok());
  Metrics metrics;
  QueueOptions options;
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
  LocalJobEvents events;
  JobQueue queue(options, store, events, metrics);
  queue.start();
  const auto oom = add_job(store, queue), bug = add_job(store, queue), odd = add_job(store, queue);
  const auto fine = add_job(store, queue);
  EXPECT_EQ(wait_terminal(events, *oom), JobState::kFailed);
  EXPECT_EQ(oom->error->status, 507);
  EXPECT_NE(oom->error->detail.find("out of memory"), std::string::npos) << oom->error->detail;
  EXPECT_EQ(wait_terminal(events, *bug), JobState::kFailed);
  EXPECT_EQ(bug->error->status, 500);
  EXPECT_NE(bug->error->detail.find("a bug in the core"), std::string::npos);
  EXPECT_EQ(wait_terminal(events, *odd), JobState::kFailed);
  EXPECT_EQ(odd->error->status, 500);
  EXPECT_EQ(wait_terminal(events, *fine), JobState::kSucceeded);
  EXPECT_NE(store.open_result(*fine), nullptr);
  EXPECT_EQ(store.open_result(*oom), nullptr);
  // The failures are recorded on disk too: a restart serves them as failed.
  JobStore reopened({dir, std::chrono::seconds(3600)});
  ASSERT_TRUE(reopened.open().ok());
  EXPECT_EQ(reopened.find(oom->id)->state, JobState::kFailed);
  EXPECT_EQ(reopened.find(fine->id)->state, JobState::kSucceeded);
  std::filesystem::remove_all(dir);
}

// A waiter returns as soon as the job's version moves and is published, or on wake_all(), and
// otherwise after its timeout.
TEST(LocalJobEvents, AWaiterWakesOnAChangeOrOnShutdownAndOtherwiseTimesOut) {
  LocalJobEvents events;
  Job job;
  auto waited = [&](uint64_t seen, std::chrono::milliseconds timeout,
                    const std::function<void()>& meanwhile) {
    const auto start = std::chrono::steady_clock::now();
    std::thread other([&] {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      meanwhile();
    });
    const uint64_t version = events.wait(job, seen, timeout);
    other.join();
    return std::make_pair(version,
                          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  };
  const auto changed = waited(0, std::chrono::seconds(5), [&] {
    {
      std::lock_guard<std::mutex> lock(job.mutex);
      ++job.version;
    }
    events.publish(job);
  });
  EXPECT_EQ(changed.first, 1u);
  EXPECT_LT(changed.second, 2.0);
  const auto woken = waited(1, std::chrono::seconds(5), [&] { events.wake_all(); });
  EXPECT_EQ(woken.first, 1u);
  EXPECT_LT(woken.second, 2.0);
  const auto quiet = waited(1, std::chrono::milliseconds(300), [] {});
  EXPECT_EQ(quiet.first, 1u);
  EXPECT_GE(quiet.second, 0.29);
  EXPECT_EQ(events.wait(job, 0, std::chrono::seconds(5)), 1u);  // already past what the caller saw
}

}  // namespace
}  // namespace mds
