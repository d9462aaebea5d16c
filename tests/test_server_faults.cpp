// The real server under hostile clients and failing storage: refused bodies that leave the
// connection in step, a full disk (507) and a read-only one (503) on a small tmpfs, and
// clients that disconnect mid-upload or mid-stream or cancel under load, checked for leaked
// threads, file descriptors and temporary files.
// (md headers first: httplib.h's <resolv.h> breaks Eigen when included before it.)
#include "helpers.h"
#include "server_fixture.h"

#include <gtest/gtest.h>
#include <httplib.h>
#include <sys/mount.h>
#include <nlohmann/json.hpp>

#include <cerrno>
#include <cstring>
#include <thread>

namespace md {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const std::string kHealthz = "GET /healthz HTTP/1.1\r\nHost: t\r\n\r\n";

std::string post_head(std::size_t length, const std::string& extra = "") {
  return "POST /v1/jobs HTTP/1.1\r\nHost: t\r\nContent-Type: model/gltf-binary\r\n" + extra +
         "Content-Length: " + std::to_string(length) + "\r\n\r\n";
}

// A tmpfs of `bytes` mounted on a fresh folder; unmounted and removed at the end. Mounting
// needs root (or CAP_SYS_ADMIN): without it the tests that use one skip.
struct TmpfsMount {
  fs::path dir;
  bool mounted = false;
  std::string why;
  explicit TmpfsMount(std::size_t bytes) : dir(test::make_temp_dir("tmpfs")) {
    mounted = ::mount("tmpfs", dir.c_str(), "tmpfs", 0, ("size=" + std::to_string(bytes)).c_str()) == 0;
    if (!mounted) why = std::strerror(errno);
  }
  ~TmpfsMount() {
    if (mounted) ::umount2(dir.c_str(), MNT_DETACH);
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  bool make_read_only() const {
    return ::mount("tmpfs", dir.c_str(), "tmpfs", MS_REMOUNT | MS_RDONLY, nullptr) == 0;
  }
};

class ServerFaults : public test::ServerFixture {
 protected:
  // POSTs a small noisy mesh; returns the status and the job id (empty unless 202).
  std::pair<int, std::string> submit(const std::string& query = "", int levels = 3) {
    auto res = client_->Post(("/v1/jobs" + query).c_str(),
                             test::noisy_octahedron_file(MeshFormat::kGlb, levels), "model/gltf-binary");
    if (!res) return {-1, ""};
    return {res->status, res->status == 202 ? json::parse(res->body)["id"].get<std::string>() : ""};
  }
  json wait_done(const std::string& id) {
    for (int i = 0; i < 3000; ++i) {
      auto res = client_->Get(("/v1/jobs/" + id).c_str());
      if (!res || res->status != 200) return {};
      json j = json::parse(res->body);
      if (j["state"] != "queued" && j["state"] != "running") return j;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    ADD_FAILURE() << "job " << id << " did not finish";
    return {};
  }
  std::vector<fs::path> temporary_files() const {
    std::vector<fs::path> found;
    std::error_code ec;
    for (auto it = fs::recursive_directory_iterator(data_, ec);
         !ec && it != fs::recursive_directory_iterator(); it.increment(ec))
      if (it->path().extension() == ".tmp") found.push_back(it->path());
    return found;
  }
};

TEST_F(ServerFaults, RefusedBodiesAreReadSoTheConnectionStaysInStep) {
  ASSERT_NO_FATAL_FAILURE(start({"--max-upload-bytes", "200000"}));
  test::RawConnection c(server_->port());
  // Over the limit by Content-Length, sent whole: 413 naming the size, then the next request.
  ASSERT_TRUE(c.send(post_head(300000) + std::string(300000, 'x')));
  auto r = c.read_response();
  EXPECT_EQ(r.status, 413) << r.head;
  EXPECT_NE(r.body.find("300000 bytes"), std::string::npos) << r.body;
  ASSERT_TRUE(c.send(kHealthz));
  EXPECT_EQ(c.read_response().status, 200);
  // Over the limit in chunks.
  std::string chunked =
      "POST /v1/jobs HTTP/1.1\r\nHost: t\r\nContent-Type: model/gltf-binary\r\nTransfer-Encoding: chunked\r\n\r\n";
  for (int i = 0; i < 6; ++i) chunked += "c350\r\n" + std::string(50000, 'y') + "\r\n";
  ASSERT_TRUE(c.send(chunked + "0\r\n\r\n"));
  EXPECT_EQ(c.read_response().status, 413);
  ASSERT_TRUE(c.send(kHealthz));
  EXPECT_EQ(c.read_response().status, 200);
  // A body made of requests is never run as requests (no smuggling past a proxy). A new
  // connection: httplib closes one after five requests.
  test::RawConnection s(server_->port());
  std::string smuggled;
  while (smuggled.size() <= 200000) smuggled += "GET /v1/info HTTP/1.1\r\nHost: t\r\n\r\n";
  ASSERT_TRUE(s.send(post_head(smuggled.size()) + smuggled));
  EXPECT_EQ(s.read_response().status, 413);
  ASSERT_TRUE(s.send(kHealthz));
  r = s.read_response();
  EXPECT_EQ(r.status, 200);
  EXPECT_EQ(r.body, R"({"status":"ok"})");
  EXPECT_EQ(s.read_response(300).status, 0) << "an answer to a request nobody sent";
  // A client that asks first (Expect: 100-continue, as curl does) is refused before it sends
  // a byte of a 10 GB body.
  test::RawConnection asks(server_->port());
  ASSERT_TRUE(asks.send(post_head(10'000'000'000, "Expect: 100-continue\r\n")));
  r = asks.read_response(2000);
  EXPECT_EQ(r.status, 413);
  EXPECT_NE(r.body.find("larger than the limit of 200000"), std::string::npos) << r.body;
}

TEST_F(ServerFaults, UploadsWithoutTheKeyAreReadAndRefused) {
  ASSERT_NO_FATAL_FAILURE(start({"--api-key", "sekret"}));
  test::RawConnection c(server_->port());
  ASSERT_TRUE(c.send(post_head(5000) + std::string(5000, 'x')));
  auto r = c.read_response();
  EXPECT_EQ(r.status, 401);
  EXPECT_NE(r.head.find("WWW-Authenticate: Bearer"), std::string::npos) << r.head;
  ASSERT_TRUE(c.send(kHealthz));
  EXPECT_EQ(c.read_response().status, 200);
  test::RawConnection asks(server_->port());
  ASSERT_TRUE(asks.send(post_head(1'000'000, "Expect: 100-continue\r\n")));
  EXPECT_EQ(asks.read_response(2000).status, 401);
}

TEST_F(ServerFaults, AFullDiskGives507AndLosesNoJob) {
  TmpfsMount disk(512 * 1024);
  if (!disk.mounted)
    GTEST_SKIP() << "cannot mount a tmpfs here (" << disk.why << "): needs root or CAP_SYS_ADMIN";
  ASSERT_NO_FATAL_FAILURE(start({}, disk.dir));
  // One job's result is stored before the disk fills, whatever the speed of the jobs against the
  // uploads (under the sanitizers the uploads fill it before any job of the loop ends).
  const auto [first_status, first] = submit();
  ASSERT_EQ(first_status, 202);
  ASSERT_EQ(wait_done(first)["state"], "succeeded");
  std::vector<std::string> accepted = {first};
  int refused = 0;
  for (int i = 0; i < 200 && refused == 0; ++i) {
    const auto [status, id] = submit();
    ASSERT_TRUE(status == 202 || status == 507) << status;
    if (status == 507) ++refused;
    if (status == 202) accepted.push_back(id);
  }
  ASSERT_EQ(refused, 1) << "the disk never filled";
  // Every accepted job ends, either with its result or failed with 507: none is lost or stuck.
  std::vector<std::string> succeeded;
  for (const std::string& id : accepted) {
    const json done = wait_done(id);
    if (done["state"] == "succeeded") {
      succeeded.push_back(id);
      auto res = client_->Get(("/v1/jobs/" + id + "/result").c_str());
      ASSERT_TRUE(res);
      EXPECT_EQ(res->status, 200);
      EXPECT_EQ(res->body.rfind("glTF", 0), 0u);
    } else {
      EXPECT_EQ(done["state"], "failed") << done.dump();
      EXPECT_EQ(done["error"]["status"], 507) << done.dump();
    }
  }
  EXPECT_FALSE(succeeded.empty());
  std::printf(
      "full disk: %zu uploads accepted (%zu succeeded, %zu failed 507 storing the result), then 507\n",
      accepted.size(), succeeded.size(), accepted.size() - succeeded.size());
  EXPECT_EQ(client_->Get("/healthz")->status, 200);
  EXPECT_TRUE(temporary_files().empty()) << temporary_files()[0];
  // Space freed: the service takes work again.
  for (const std::string& id : accepted) client_->Delete(("/v1/jobs/" + id).c_str());
  const auto [status, id] = submit();
  ASSERT_EQ(status, 202);
  EXPECT_EQ(wait_done(id)["state"], "succeeded");
}

TEST_F(ServerFaults, AReadOnlyDataDirectoryGives503AndKeepsServingResults) {
  TmpfsMount disk(8u << 20);
  if (!disk.mounted)
    GTEST_SKIP() << "cannot mount a tmpfs here (" << disk.why << "): needs root or CAP_SYS_ADMIN";
  ASSERT_NO_FATAL_FAILURE(start({}, disk.dir));
  const auto [first_status, first] = submit();
  ASSERT_EQ(first_status, 202);
  ASSERT_EQ(wait_done(first)["state"], "succeeded");
  ASSERT_TRUE(disk.make_read_only()) << std::strerror(errno);
  auto res = client_->Post("/v1/jobs", test::noisy_octahedron_file(MeshFormat::kGlb), "model/gltf-binary");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 503) << res->body;
  EXPECT_EQ(res->get_header_value("Content-Type"), "application/problem+json");
  EXPECT_NE(res->body.find("cannot store the upload"), std::string::npos) << res->body;
  std::this_thread::sleep_for(
      std::chrono::milliseconds(1100));  // the store's write probe is cached for a second
  auto ready = client_->Get("/readyz");
  ASSERT_TRUE(ready);
  EXPECT_EQ(ready->status, 503) << "a server whose store cannot write must not take traffic";
  EXPECT_EQ(client_->Get(("/v1/jobs/" + first + "/result").c_str())->status, 200);
  EXPECT_EQ(client_->Get("/healthz")->status, 200);
}

TEST_F(ServerFaults, DisconnectsAndCancellationsLeakNoThreadsFilesOrDescriptors) {
  ASSERT_NO_FATAL_FAILURE(start({"--workers", "1"}));
  const pid_t pid = server_->pid();
  // Warm up: one job with its event stream, so everything made lazily exists.
  const auto [warm_status, warm] = submit();
  ASSERT_EQ(warm_status, 202);
  client_->Get(("/v1/jobs/" + warm + "/events").c_str(), [](const char*, size_t) { return true; });
  wait_done(warm);
  client_.reset();
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const int fds_before = test::open_fd_count(pid), threads_before = test::thread_count(pid);
  ASSERT_GT(fds_before, 0);

  // 20 uploads cut off mid-body.
  for (int i = 0; i < 20; ++i) {
    test::RawConnection c(server_->port());
    c.send(post_head(100000) + std::string(5000, 'x'));
  }
  // A long job; 10 event streams on it that leave after the first event; then 10 queued jobs,
  // and every one of them cancelled.
  client_ = std::make_unique<httplib::Client>("127.0.0.1", server_->port());
  const auto [long_status, long_job] = submit(test::fixed_length_query(1000), 5);
  ASSERT_EQ(long_status, 202);
  std::vector<std::thread> followers;
  for (int i = 0; i < 10; ++i) {
    followers.emplace_back([&] {
      httplib::Client follower("127.0.0.1", server_->port());
      follower.Get(("/v1/jobs/" + long_job + "/events").c_str(), [](const char*, size_t) { return false; });
    });
  }
  for (std::thread& t : followers) t.join();
  std::vector<std::string> ids = {long_job};
  for (int i = 0; i < 10; ++i) ids.push_back(submit(test::fixed_length_query(1000), 4).second);
  for (const std::string& id : ids) EXPECT_EQ(client_->Delete(("/v1/jobs/" + id).c_str())->status, 202) << id;
  for (const std::string& id : ids) EXPECT_EQ(wait_done(id)["state"], "cancelled") << id;
  client_.reset();

  // Connections close as the server notices their clients left; give it a moment.
  int fds_after = -1, threads_after = -1;
  for (int i = 0; i < 100; ++i) {
    fds_after = test::open_fd_count(pid);
    threads_after = test::thread_count(pid);
    if (fds_after == fds_before && threads_after == threads_before) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  std::printf("after 20 cut-off uploads, 10 streams left early, 11 cancels: fds %d -> %d, threads %d -> %d\n",
              fds_before, fds_after, threads_before, threads_after);
  EXPECT_EQ(fds_after, fds_before);
  EXPECT_EQ(threads_after, threads_before);
  EXPECT_TRUE(temporary_files().empty());
}

}  // namespace
}  // namespace md
