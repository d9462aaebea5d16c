// The reverse proxy the deployment examples put in front of the server: Debian's nginx with
// docker/nginx.conf (only the upstream, the listen address and the temporary paths changed),
// started on a free loopback port in front of the real server, and the slow-client cases of
// issue #18 sent through it as well as directly. nginx is installed by scripts/setup.sh --test.
// (md headers first: httplib.h's <resolv.h> breaks Eigen when included before it.)
#include "helpers.h"
#include "server_fixture.h"

#include <gtest/gtest.h>
#include <httplib.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <thread>

namespace md {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using test::seconds_since;
using test::SteadyClock;

int free_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr);
  socklen_t len = sizeof addr;
  getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  ::close(fd);
  return ntohs(addr.sin_port);
}

void replace_once(std::string& text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  ASSERT_NE(at, std::string::npos) << "docker/nginx.conf no longer contains '" << from << "'";
  text.replace(at, from.size(), to);
}

// nginx with docker/nginx.conf in front of the server on `upstream_port`; stopped at the end.
class NginxFront {
 public:
  void start(int upstream_port) {
    prefix_ = test::make_temp_dir("nginx");
    ::chmod(prefix_.c_str(), 0777);  // its workers run as nobody and keep request bodies here
    std::string conf = test::read_file(fs::path(MESHDENOISE_SOURCE_DIR) / "docker/nginx.conf");
    port_ = free_port();
    replace_once(conf, "server meshdenoise:8080;", "server 127.0.0.1:" + std::to_string(upstream_port) + ";");
    replace_once(conf, "listen 8080;", "listen 127.0.0.1:" + std::to_string(port_) + ";");
    replace_once(conf, "pid /tmp/meshdenoise-nginx.pid;", "pid " + (prefix_ / "nginx.pid").string() + ";");
    for (std::size_t at; (at = conf.find("/tmp/nginx-")) != std::string::npos;)
      conf.replace(at, 11, prefix_.string() + "/");
    test::write_file(prefix_ / "nginx.conf", conf);
    pid_ = fork();
    if (pid_ == 0) {
      const int log = ::open((prefix_ / "stderr.log").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      dup2(log, 2);
      const std::string conf_path = (prefix_ / "nginx.conf").string(),
                        error_log = (prefix_ / "error.log").string();
      execl("/usr/sbin/nginx", "nginx", "-c", conf_path.c_str(), "-p", prefix_.c_str(), "-e",
            error_log.c_str(), "-g", "daemon off;", static_cast<char*>(nullptr));
      _exit(127);
    }
    for (int i = 0; i < 200; ++i, std::this_thread::sleep_for(std::chrono::milliseconds(20))) {
      test::RawConnection probe(port_);
      if (probe.connected()) return;
    }
    ADD_FAILURE() << "nginx did not start:\n" << log();
  }
  ~NginxFront() {
    if (pid_ > 0) {
      kill(pid_, SIGTERM);
      waitpid(pid_, nullptr, 0);
    }
    std::error_code ec;
    if (!prefix_.empty()) fs::remove_all(prefix_, ec);
  }
  int port() const { return port_; }
  std::string log() const {
    return test::read_file(prefix_ / "stderr.log") + test::read_file(prefix_ / "error.log");
  }

 private:
  fs::path prefix_;
  pid_t pid_ = -1;
  int port_ = -1;
};

class Proxy : public test::ServerFixture {
 protected:
  void SetUp() override {
    ASSERT_TRUE(fs::exists("/usr/sbin/nginx")) << "nginx is missing: run scripts/setup.sh --test";
    // Every connection comes from nginx: the per-address limit is nginx's (limit_conn), as in compose.
    ASSERT_NO_FATAL_FAILURE(start({"--max-connections-per-client", "0"}));
    ASSERT_NO_FATAL_FAILURE(nginx_.start(server_->port()));
  }
  double healthz_seconds(int port) {
    const auto t = SteadyClock::now();
    test::RawConnection c(port);
    c.send("GET /healthz HTTP/1.1\r\nHost: t\r\n\r\n");
    EXPECT_EQ(c.read_response(10000).status, 200) << "port " << port;
    return seconds_since(t);
  }
  NginxFront nginx_;
};

TEST_F(Proxy, SlowAndIdleClientsCostNoProbeItsAnswerThroughTheProxyOrDirectly) {
  std::vector<std::unique_ptr<test::RawConnection>> held;
  for (int port : {nginx_.port(), server_->port()}) {
    for (int i = 0; i < 200; ++i) {
      held.push_back(std::make_unique<test::RawConnection>(port));
      held.back()->send("GET /heal");
    }
  }
  std::vector<std::unique_ptr<test::RawConnection>> trickle;
  for (int i = 0; i < 40; ++i)
    trickle.push_back(std::make_unique<test::RawConnection>(i % 2 ? nginx_.port() : server_->port()));
  for (int step = 0; step < 10; ++step) {
    for (auto& c : trickle) c->send("G");
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  const double via_proxy = healthz_seconds(nginx_.port()), direct = healthz_seconds(server_->port());
  std::printf(
      "/healthz with 200 half-sent connections and 20 trickling on each of nginx and the server: %.3f s through "
      "nginx, %.3f s directly\n",
      via_proxy, direct);
  EXPECT_LT(via_proxy, 1.0) << nginx_.log();
  EXPECT_LT(direct, 1.0);
}

TEST_F(Proxy, AJobThroughTheProxyStreamsItsEventsAndReturnsTheServersBytes) {
  httplib::Client via("127.0.0.1", nginx_.port());
  via.set_read_timeout(60);
  const std::string mesh = test::noisy_octahedron_file(MeshFormat::kGlb, 4);
  auto res = via.Post("/v1/jobs?iterations=20", mesh, "model/gltf-binary");
  ASSERT_TRUE(res) << nginx_.log();
  ASSERT_EQ(res->status, 202) << res->body;
  const std::string id = json::parse(res->body)["id"];
  std::string events;
  via.Get(("/v1/jobs/" + id + "/events").c_str(), [&](const char* data, size_t n) {
    events.append(data, n);
    return events.find("event: succeeded") == std::string::npos;
  });
  EXPECT_NE(events.find("event: succeeded"), std::string::npos) << events.substr(0, 400);
  auto through = via.Get(("/v1/jobs/" + id + "/result").c_str());
  auto direct = client_->Get(("/v1/jobs/" + id + "/result").c_str());
  ASSERT_TRUE(through && direct);
  EXPECT_EQ(through->status, 200);
  EXPECT_EQ(through->body, direct->body);
  // A chunked upload through the proxy (nginx buffers it and passes it on whole).
  httplib::Client chunked("127.0.0.1", nginx_.port());
  auto streamed = chunked.Post(
      "/v1/jobs",
      [&](size_t offset, httplib::DataSink& sink) {
        const std::size_t n = std::min<std::size_t>(4096, mesh.size() - offset);
        sink.write(mesh.data() + offset, n);
        if (offset + n == mesh.size()) sink.done();
        return true;
      },
      "model/gltf-binary");
  ASSERT_TRUE(streamed);
  EXPECT_EQ(streamed->status, 202) << streamed->body;
}

}  // namespace
}  // namespace md
