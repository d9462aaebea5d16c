// The real server against what an attacker sends, over raw sockets: every byte in every part of
// a request, framing that parsers disagree on (request smuggling), header floods, idle, slow and
// streaming clients that would hold every thread, SIGTERM with clients that never leave, racing
// DELETEs, and downloads that must not be held in memory. Each case is one of issue #18's.
// (md headers first: httplib.h's <resolv.h> breaks Eigen when included before it.)
#include "helpers.h"
#include "server_fixture.h"

#include <gtest/gtest.h>
#include <httplib.h>
#include <nlohmann/json.hpp>

#include <atomic>
#include <cstdio>
#include <thread>

namespace md {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using test::seconds_since;
using test::SteadyClock;

// What the server allows itself after SIGTERM's grace (a budget, not a speed): stopped jobs
// have 5 s to be given back to the queue (durable writes, which a busy disk can make take
// seconds), then requests and event streams 1 s.
constexpr double kExitAfterGraceSeconds = 5 + 1;

class Hostile : public test::ServerFixture {
 protected:
  // One request on a fresh connection: the status of the first answer (0: none within the timeout).
  int status_of(const std::string& request, int timeout_ms = 3000) {
    test::RawConnection c(server_->port());
    c.send(request);
    return c.read_response(timeout_ms).status;
  }
  // /healthz on a fresh connection from 127.0.0.1: seconds until its 200 (fails the test if none).
  double healthz_seconds() {
    const auto t = SteadyClock::now();
    EXPECT_EQ(status_of("GET /healthz HTTP/1.1\r\nHost: t\r\n\r\n", 10000), 200);
    return seconds_since(t);
  }
  std::string submit(const std::string& query, int levels = 3) {
    auto res = client_->Post(("/v1/jobs" + query).c_str(),
                             test::noisy_octahedron_file(MeshFormat::kGlb, levels), "model/gltf-binary");
    EXPECT_TRUE(res && res->status == 202) << (res ? res->body : "no answer");
    return res && res->status == 202 ? json::parse(res->body)["id"].get<std::string>() : "";
  }
  std::string state_of(const std::string& id) {
    auto res = client_->Get(("/v1/jobs/" + id).c_str());
    return res && res->status == 200 ? json::parse(res->body)["state"].get<std::string>() : "gone";
  }
};

// Under AddressSanitizer (the suite's second pass) freed memory waits in the sanitizer's
// quarantine, up to 256 MB by design, and counts in the process's RSS. The memory tests measure
// the server's own use, so they start it with the quarantine off; a build without the sanitizer
// ignores the variable.
class ServerWithoutQuarantine {
 public:
  ServerWithoutQuarantine() {
    const char* old = std::getenv("ASAN_OPTIONS");
    had_ = old != nullptr;
    saved_ = had_ ? old : "";
    const std::string mine = "quarantine_size_mb=0:thread_local_quarantine_size_kb=0";
    setenv("ASAN_OPTIONS", (saved_.empty() ? mine : saved_ + ":" + mine).c_str(), 1);
  }
  ~ServerWithoutQuarantine() {
    if (had_)
      setenv("ASAN_OPTIONS", saved_.c_str(), 1);
    else
      unsetenv("ASAN_OPTIONS");
  }

 private:
  bool had_ = false;
  std::string saved_;
};

std::string percent(int byte) {
  char buf[4];
  std::snprintf(buf, sizeof buf, "%%%02X", byte);
  return buf;
}

// Sends every byte, percent-encoded and raw, in the path, the query, a header value and a form
// field; returns how many answers were 5xx or missing (the server must refuse or serve, not fail).
int every_byte_everywhere(int port, const std::string& auth) {
  int bad = 0;
  auto check = [&](const std::string& request) {
    test::RawConnection c(port);
    c.send(request);
    const int status = c.read_response(3000).status;
    if (status == 0 || status >= 500) {
      ++bad;
      ADD_FAILURE() << "status " << status << " for " << request.substr(0, 80);
    }
  };
  const std::string host = "Host: t\r\n" + auth;
  for (int b = 0; b < 256; ++b) {
    const std::string raw(1, static_cast<char>(b));
    check("GET /" + percent(b) + " HTTP/1.1\r\n" + host + "\r\n");
    check("GET /v1/jobs/" + percent(b) + percent(255 - b) + " HTTP/1.1\r\n" + host + "\r\n");
    check("POST /" + percent(b) + " HTTP/1.1\r\n" + host + "Content-Length: 3\r\n\r\nabc");
    check("GET /x" + raw + "y HTTP/1.1\r\n" + host + "\r\n");
    check("GET /v1/info?iterations=" + percent(b) + "&m" + raw + "=1 HTTP/1.1\r\n" + host + "\r\n");
    check("GET /healthz HTTP/1.1\r\n" + host + "X-Request-Id: a" + raw + "b\r\nX-Probe: " + raw + percent(b) +
          "\r\n\r\n");
    const std::string form = "--XyZ\r\nContent-Disposition: form-data; name=\"iterations\"\r\n\r\n" + raw +
                             "\r\n--XyZ\r\nContent-Disposition: form-data; name=\"m" + raw +
                             "\"\r\n\r\n1\r\n--XyZ--\r\n";
    check("POST /v1/jobs HTTP/1.1\r\n" + host +
          "Content-Type: multipart/form-data; boundary=XyZ\r\nContent-Length: " +
          std::to_string(form.size()) + "\r\n\r\n" + form);
  }
  return bad;
}

TEST_F(Hostile, EveryByteInEveryPartOfARequestIsRefusedOrServedNeverFatal) {
  const std::vector<std::vector<std::string>> setups = {{}, {"--api-key", "k", "--log-json"}, {"--log-json"}};
  for (const auto& args : setups) {
    ASSERT_NO_FATAL_FAILURE(start(args));
    const std::string auth = args.size() > 1 ? "Authorization: Bearer k\r\n" : "";
    EXPECT_EQ(every_byte_everywhere(server_->port(), auth), 0);
    if (!auth.empty()) {
      EXPECT_EQ(every_byte_everywhere(server_->port(), ""), 0) << "without the key";
    }
    EXPECT_TRUE(server_->running());
    EXPECT_EQ(status_of("GET /healthz HTTP/1.1\r\nHost: t\r\n\r\n"), 200) << "the server died";
    // The cases of the report, exactly.
    EXPECT_EQ(status_of("GET /%ff HTTP/1.1\r\nHost: t\r\n" + auth + "\r\n"), 404);
    EXPECT_EQ(status_of("GET /v1/jobs/%ff%fe%fd HTTP/1.1\r\nHost: t\r\n" + auth + "\r\n"), 404);
    if (!auth.empty()) {
      EXPECT_EQ(status_of("POST /%ff HTTP/1.1\r\nHost: t\r\nContent-Length: 3\r\n\r\nabc"), 401);
    }
    TearDown();
  }
}

TEST_F(Hostile, AmbiguousFramingIsRefusedAndClosesTheConnection) {
  ASSERT_NO_FATAL_FAILURE(start());
  const std::string next = "GET /v1/info HTTP/1.1\r\nHost: t\r\n\r\n";
  const std::string post = "POST /v1/jobs HTTP/1.1\r\nHost: t\r\nContent-Type: model/gltf-binary\r\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"Content-Length with Transfer-Encoding",
       post + "Content-Length: 5\r\nTransfer-Encoding: chunked\r\n\r\n0\r\n\r\n"},
      {"two different Content-Lengths", post + "Content-Length: 5\r\nContent-Length: 6\r\n\r\nabcdef"},
      {"Content-Length 5abc", post + "Content-Length: 5abc\r\n\r\nabcde"},
      {"Content-Length -1", post + "Content-Length: -1\r\n\r\n"},
      {"Content-Length 2^64", post + "Content-Length: 18446744073709551616\r\n\r\n"},
      {"Transfer-Encoding gzip", post + "Transfer-Encoding: gzip\r\n\r\n"},
      {"Transfer-Encoding chunked, chunked", post + "Transfer-Encoding: chunked, chunked\r\n\r\n0\r\n\r\n"},
      {"chunk size -5", post + "Transfer-Encoding: chunked\r\n\r\n-5\r\nabc\r\n"},
      {"chunk size past 2^64", post + "Transfer-Encoding: chunked\r\n\r\n10000000000000000\r\nabc\r\n"},
      {"gzip body that is not gzip", post + "Content-Encoding: gzip\r\nContent-Length: 10\r\n\r\n0123456789"},
      {"obs-fold", "GET /healthz HTTP/1.1\r\nHost: t\r\nX-A: 1\r\n  folded\r\n\r\n"},
      {"space before colon", "GET /healthz HTTP/1.1\r\nHost: t\r\nContent-Length : 3\r\n\r\nabc"},
      {"bare LF", "GET /healthz HTTP/1.1\nHost: t\n\n"},
      {"HTTP/1.1 without Host", "GET /healthz HTTP/1.1\r\n\r\n"},
  };
  for (const auto& [what, request] : cases) {
    test::RawConnection c(server_->port());
    const auto t = SteadyClock::now();
    ASSERT_TRUE(c.send(request + next)) << what;
    const auto r = c.read_response(3000);
    EXPECT_EQ(r.status, 400) << what << "\n" << r.head << r.body;
    EXPECT_LT(seconds_since(t), 2.0) << what << ": the answer must not wait for a timeout";
    EXPECT_EQ(c.read_response(500).status, 0) << what << ": bytes after a refused request were served";
    EXPECT_TRUE(c.closed_by_server(3000)) << what;
  }
  // A body is never a request: GET with a body made of a request gets one answer, then a close.
  test::RawConnection smuggle(server_->port());
  ASSERT_TRUE(smuggle.send("GET /healthz HTTP/1.1\r\nHost: t\r\nContent-Length: " +
                           std::to_string(next.size()) + "\r\n\r\n" + next));
  auto r = smuggle.read_response();
  EXPECT_EQ(r.status, 200);
  EXPECT_NE(r.head.find("Connection: close"), std::string::npos) << r.head;
  EXPECT_EQ(smuggle.read_response(500).status, 0) << "the body was answered as a request";
  // Pipelined requests in one write are all answered, in order.
  test::RawConnection pipelined(server_->port());
  ASSERT_TRUE(pipelined.send(
      "GET /healthz HTTP/1.1\r\nHost: t\r\n\r\nGET /readyz HTTP/1.1\r\nHost: t\r\n\r\n" + next));
  EXPECT_EQ(pipelined.read_response().body, R"({"status":"ok"})");
  EXPECT_EQ(pipelined.read_response().body, R"({"status":"ready"})");
  EXPECT_NE(pipelined.read_response().body.find("\"methods\""), std::string::npos);
  // A valid chunked upload still works, and the connection stays usable after it.
  test::RawConnection chunked(server_->port());
  const std::string mesh = test::noisy_octahedron_file(MeshFormat::kGlb);
  ASSERT_TRUE(chunked.send(post + "Transfer-Encoding: chunked\r\n\r\n"));
  char size[32];
  std::snprintf(size, sizeof size, "%zx;ext=1\r\n", mesh.size());
  ASSERT_TRUE(chunked.send(size + mesh + "\r\n0\r\n\r\n" + next));
  EXPECT_EQ(chunked.read_response().status, 202);
  EXPECT_EQ(chunked.read_response().status, 200);
  EXPECT_EQ(status_of("GET /healthz HTTP/1.1\r\nHost: t\r\n\r\n"), 200);
}

TEST_F(Hostile, SmallerRulesGetTheRightStatus) {
  ASSERT_NO_FATAL_FAILURE(start({"--api-key", "k"}));
  const std::string key = "Authorization: Bearer k\r\n";
  const std::string mesh = test::noisy_octahedron_file(MeshFormat::kGlb);
  auto r = [&](const std::string& request) {
    test::RawConnection c(server_->port());
    c.send(request);
    return c.read_response(3000);
  };
  EXPECT_EQ(r("POST /nowhere HTTP/1.1\r\nHost: t\r\nContent-Length: 3\r\n\r\nabc").status, 401)
      << "401 before 404";
  EXPECT_EQ(r("POST /nowhere HTTP/1.1\r\nHost: t\r\n" + key + "Content-Length: 3\r\n\r\nabc").status, 404);
  auto compress = r("POST /v1/jobs HTTP/1.1\r\nHost: t\r\n" + key +
                    "Content-Encoding: compress\r\nContent-Length: 3\r\n\r\nabc");
  EXPECT_EQ(compress.status, 415);
  EXPECT_NE(compress.body.find("compress"), std::string::npos) << compress.body;
  auto repeated = r("POST /v1/jobs?iterations=1&iterations=1000 HTTP/1.1\r\nHost: t\r\n" + key +
                    "Content-Type: model/gltf-binary\r\nContent-Length: " + std::to_string(mesh.size()) +
                    "\r\n\r\n" + mesh);
  EXPECT_EQ(repeated.status, 400);
  EXPECT_NE(repeated.body.find("more than once"), std::string::npos) << repeated.body;
  const std::string two_files =
      "--B\r\nContent-Disposition: form-data; name=\"file\"; filename=\"a.glb\"\r\n\r\n" + mesh +
      "\r\n--B\r\nContent-Disposition: form-data; name=\"file\"; filename=\"b.glb\"\r\n\r\n" + mesh +
      "\r\n--B--\r\n";
  auto several =
      r("POST /v1/jobs HTTP/1.1\r\nHost: t\r\n" + key + "Content-Type: multipart/form-data; boundary=B\r\n" +
        "Content-Length: " + std::to_string(two_files.size()) + "\r\n\r\n" + two_files);
  EXPECT_EQ(several.status, 400);
  EXPECT_NE(several.body.find("several 'file' parts"), std::string::npos) << several.body;
  auto long_target = r("GET /" + std::string(20000, 'a') + " HTTP/1.1\r\nHost: t\r\n\r\n");
  EXPECT_EQ(long_target.status, 414);
  EXPECT_NE(long_target.body.find("\"title\":\"URI too long\""), std::string::npos) << long_target.body;
  EXPECT_EQ(r("GET /healthz HTTP/2.0\r\nHost: t\r\n\r\n").status, 505);
  EXPECT_EQ(r("BREW /healthz HTTP/1.1\r\nHost: t\r\n\r\n").status, 501);
}

TEST_F(Hostile, SyncDenoiseHonoursMaxVertices) {
  ASSERT_NO_FATAL_FAILURE(start({"--max-vertices", "100", "--sync-max-vertices", "100000"}));
  auto res = client_->Post("/v1/denoise", test::noisy_octahedron_file(MeshFormat::kGlb), "model/gltf-binary");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 413) << res->body;
  EXPECT_NE(res->body.find("up to 100 vertices"), std::string::npos) << res->body;
}

// A request head with `count` headers of `bytes` each, sent while a reader waits for the answer.
int flood(int port, int count, std::size_t bytes) {
  test::RawConnection c(port);
  std::thread sender([&] {
    std::string line = "X-Flood: " + std::string(bytes, 'v') + "\r\n";
    c.send("GET /healthz HTTP/1.1\r\nHost: t\r\n");
    for (int i = 0; i < count && c.send(line); ++i) {
    }
  });
  const int status = c.read_response(20000).status;
  sender.join();  // ends when the server closes the connection
  return status;
}

struct FloodMemory {
  long after_one = 0, peak = 0, after = 0;  // RSS in KiB
};

// One flood, then 8 at once, then a 200 MB request line; the RSS after each.
FloodMemory flood_round(int port, pid_t pid) {
  FloodMemory m;
  EXPECT_EQ(flood(port, 10000, 8000), 431);
  m.after_one = test::rss_kib(pid);
  std::vector<std::thread> floods;
  std::atomic<int> refused{0};
  for (int i = 0; i < 8; ++i) floods.emplace_back([&] { refused += flood(port, 10000, 8000) == 431; });
  for (int i = 0; i < 20; ++i, std::this_thread::sleep_for(std::chrono::milliseconds(50)))
    m.peak = std::max(m.peak, test::rss_kib(pid));
  for (auto& t : floods) t.join();
  EXPECT_EQ(refused.load(), 8);
  test::RawConnection line(port);
  std::thread sender([&] { line.send("GET /" + std::string(200u << 20, 'a')); });
  EXPECT_EQ(line.read_response(20000).status, 414);
  sender.join();
  m.after = test::rss_kib(pid);
  return m;
}

TEST_F(Hostile, HeaderFloodsAndHugeRequestLinesAreRefusedBeforeTheMemoryIsSpent) {
  {
    ServerWithoutQuarantine environment;
    ASSERT_NO_FATAL_FAILURE(start());
  }
  const pid_t pid = server_->pid();
  EXPECT_LT(healthz_seconds(), 1.0);
  // Each round sends 840 MB. The first one also pays for what any first use of 9 connection threads
  // costs once (their stacks, and the sanitizer's per-thread caches in that build); the second,
  // measured from where the first left off, must cost only its own few buffers and keep nothing.
  const long start_rss = test::rss_kib(pid);
  const FloodMemory first = flood_round(server_->port(), pid);
  const long warm = test::rss_kib(pid);
  const FloodMemory second = flood_round(server_->port(), pid);
  std::printf(
      "RSS: %ld KiB at start, peak %ld in a first round of floods (a 10,000-header flood, 8 at once, a 200 MB "
      "request line), %ld after; in a second round %ld after one flood, peak %ld, %ld after\n",
      start_rss, first.peak, warm, second.after_one, second.peak, second.after);
  EXPECT_LT(first.peak - start_rss, 8192);
  EXPECT_LT(warm - start_rss, 8192);
  EXPECT_LT(second.after_one - warm, 4096);
  EXPECT_LT(second.peak - warm, 8192);
  EXPECT_LT(second.after - warm, 4096);
  EXPECT_LT(healthz_seconds(), 1.0);
}

TEST_F(Hostile, IdleAndSlowClientsCostNoProbeItsAnswer) {
  ASSERT_NO_FATAL_FAILURE(start({"--header-timeout", "2", "--max-connections-per-client", "0"}));
  std::vector<std::unique_ptr<test::RawConnection>> held;
  for (int i = 0; i < 200; ++i) {
    held.push_back(std::make_unique<test::RawConnection>(server_->port()));
    held.back()->send("GET /heal");
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const double with_half_sent = healthz_seconds();
  // 40 clients trickling a byte at a time: the deadline is for the whole head.
  std::vector<std::unique_ptr<test::RawConnection>> trickle;
  for (int i = 0; i < 40; ++i) trickle.push_back(std::make_unique<test::RawConnection>(server_->port()));
  const auto t = SteadyClock::now();
  for (int step = 0; step < 30; ++step) {
    for (auto& c : trickle) c->send("G");
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  const double with_trickle = healthz_seconds();
  int timed_out = 0;
  for (auto& c : held) {
    const auto r = c->read_response(3000);
    timed_out += r.status == 408;
  }
  int trickle_closed = 0;
  for (auto& c : trickle) trickle_closed += c->closed_by_server(100);
  std::printf(
      "/healthz: %.3f s with 200 half-sent connections, %.3f s with 40 trickling; %d of 200 got 408, %d of 40 "
      "trickling closed after %.1f s\n",
      with_half_sent, with_trickle, timed_out, trickle_closed, seconds_since(t));
  EXPECT_LT(with_half_sent, 1.0);
  EXPECT_LT(with_trickle, 1.0);
  EXPECT_EQ(timed_out, 200);
  EXPECT_EQ(trickle_closed, 40);
}

TEST_F(Hostile, ConnectionLimitsRefuseFastPerClientAndInAll) {
  ASSERT_NO_FATAL_FAILURE(start({"--max-connections-per-client", "20", "--max-connections", "60"}));
  std::vector<std::unique_ptr<test::RawConnection>> held;
  for (int i = 0; i < 20; ++i)
    held.push_back(std::make_unique<test::RawConnection>(server_->port(), "127.0.0.2"));
  test::RawConnection over(server_->port(), "127.0.0.2");
  const auto t = SteadyClock::now();
  const auto r = over.read_response(2000);
  EXPECT_EQ(r.status, 503) << "the 21st connection from one address";
  EXPECT_LT(seconds_since(t), 1.0);
  EXPECT_NE(r.body.find("limit per client"), std::string::npos) << r.body;
  EXPECT_LT(healthz_seconds(), 1.0) << "another address is still served";
  for (int i = 0; i < 20; ++i)
    held.push_back(std::make_unique<test::RawConnection>(server_->port(), "127.0.0.3"));
  for (int i = 0; i < 20; ++i)
    held.push_back(std::make_unique<test::RawConnection>(server_->port(), "127.0.0.4"));
  // The server accepts them one by one: within a few seconds a further connection is past the limit.
  int past_limit = 0;
  for (const auto t = SteadyClock::now(); past_limit != 503 && seconds_since(t) < 5;)
    past_limit = status_of("GET /healthz HTTP/1.1\r\nHost: t\r\n\r\n");
  EXPECT_EQ(past_limit, 503) << "past the limit in all";
  held.clear();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_LT(healthz_seconds(), 1.0);
}

TEST_F(Hostile, EventStreamsCannotTakeEveryThreadAndEndAtShutdown) {
  ASSERT_NO_FATAL_FAILURE(start({"--workers", "1", "--shutdown-grace", "2", "--max-sse-clients", "48",
                                 "--max-connections-per-client", "0"}));
  const std::string running = submit(test::fixed_length_query(1000), 6);
  const std::string queued = submit(test::fixed_length_query(1000), 3);
  std::vector<std::unique_ptr<test::RawConnection>> streams;
  for (int i = 0; i < 200; ++i) {
    streams.push_back(std::make_unique<test::RawConnection>(server_->port()));
    streams.back()->send("GET /v1/jobs/" + (i % 2 ? running : queued) +
                         "/events HTTP/1.1\r\nHost: t\r\n\r\n");
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const double latency = healthz_seconds();
  const auto poll_start = SteadyClock::now();
  EXPECT_EQ(state_of(queued), "queued");
  const double poll = seconds_since(poll_start);
  int refused = 0, open = 0;
  for (auto& s : streams) {
    const int status = s->read_response(1000).status;
    refused += status == 503;
    open += status == 200;
  }
  std::printf("200 event streams: %d open, %d refused with 503; /healthz %.3f s, a status poll %.3f s\n",
              open, refused, latency, poll);
  EXPECT_EQ(open, 48);
  EXPECT_EQ(refused, 200 - 48);
  EXPECT_LT(latency, 1.0);
  EXPECT_LT(poll, 1.0);
  // SIGTERM: every open stream gets a final event and the process exits within grace + 1 s,
  // although no client leaves.
  const auto t = SteadyClock::now();
  EXPECT_EQ(server_->stop(SIGTERM, 10), 0);
  const double exit_seconds = seconds_since(t);
  int final_events = 0;
  for (auto& s : streams) {
    s->closed_by_server(100);
    const std::string& got = s->received();
    const bool ended =
        got.find("event: shutdown") != std::string::npos || got.find("event: failed") != std::string::npos;
    final_events += ended;
    if (!ended && !got.empty())
      ADD_FAILURE() << "a stream ended without a final event:\n"
                    << got.substr(got.size() > 600 ? got.size() - 600 : 0);
  }
  std::printf(
      "SIGTERM with 48 open streams: exited after %.2f s (grace 2 s); %d streams ended with a final event\n",
      exit_seconds, final_events);
  EXPECT_LT(exit_seconds, 2 + kExitAfterGraceSeconds);
  EXPECT_EQ(final_events, 48);
}

TEST_F(Hostile, A204ForDeleteIsFinalEvenAgainstAConcurrentDeleteAndARestart) {
  ASSERT_NO_FATAL_FAILURE(start({"--workers", "1"}));
  const std::string blocker =
      submit(test::fixed_length_query(1000), 6);  // keeps the worker busy: the others stay queued
  std::vector<std::string> deleted;
  int with_204 = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const std::string id = submit(test::fixed_length_query(1000));
    std::atomic<int> no_content{0};
    auto del = [&] {
      httplib::Client c("127.0.0.1", server_->port());
      auto res = c.Delete(("/v1/jobs/" + id).c_str());
      if (res && res->status == 204) ++no_content;
      if (!res || (res->status != 202 && res->status != 204 && res->status != 404))
        ADD_FAILURE() << "DELETE answered " << (res ? res->status : 0);
    };
    std::thread a(del), b(del);
    a.join();
    b.join();
    if (no_content == 0) del();  // both saw it queued: a DELETE of the cancelled job removes it
    with_204 += no_content > 0;
    EXPECT_EQ(client_->Get(("/v1/jobs/" + id).c_str())->status, 404)
        << "after a 204, job " << id << " is still there";
    EXPECT_FALSE(fs::exists(data_ / "jobs" / id)) << "its folder survived the 204";
    deleted.push_back(id);
  }
  client_->Delete(("/v1/jobs/" + blocker).c_str());
  // A restart reads the store again: nothing deleted comes back.
  ASSERT_EQ(server_->stop(SIGTERM, 30), 0);
  ASSERT_NO_FATAL_FAILURE(restart());
  int came_back = 0;
  for (const std::string& id : deleted) came_back += client_->Get(("/v1/jobs/" + id).c_str())->status != 404;
  std::printf("%zu jobs deleted under concurrent DELETEs, %d came back after a restart\n", deleted.size(),
              came_back);
  EXPECT_EQ(came_back, 0);
  EXPECT_EQ(with_204, 40) << "every trial ends with a 204";
}

TEST_F(Hostile, ResultsAreStreamedFromDiskInBoundedMemory) {
  {
    ServerWithoutQuarantine environment;
    ASSERT_NO_FATAL_FAILURE(start());
  }
  const std::string id = submit("?method=laplacian&iterations=1", 8);  // 524,288 triangles
  for (int i = 0; i < 2400 && state_of(id) != "succeeded"; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_EQ(state_of(id), "succeeded");
  auto whole = client_->Get(("/v1/jobs/" + id + "/result").c_str());
  ASSERT_TRUE(whole && whole->status == 200);
  const std::size_t size = whole->body.size();
  const pid_t pid = server_->pid();
  const long before = test::rss_kib(pid);
  std::atomic<long> peak{before};
  std::atomic<bool> done{false};
  std::thread sampler([&] {
    while (!done) {
      peak = std::max(peak.load(), test::rss_kib(pid));
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  });
  std::vector<std::thread> downloads;
  std::atomic<int> identical{0};
  for (int i = 0; i < 6; ++i)
    downloads.emplace_back([&] {
      test::RawConnection c(server_->port());
      c.send("GET /v1/jobs/" + id + "/result HTTP/1.1\r\nHost: t\r\n\r\n");
      std::this_thread::sleep_for(
          std::chrono::milliseconds(300));  // slow readers: the server must not buffer for them
      identical += c.read_response(30000).body == whole->body;
    });
  for (auto& t : downloads) t.join();
  done = true;
  sampler.join();
  std::printf("6 concurrent downloads of a %zu-byte result: RSS %ld -> peak %ld KiB\n", size, before,
              peak.load());
  EXPECT_EQ(identical.load(), 6);
  EXPECT_GT(size, 8u << 20);
  EXPECT_LT((peak.load() - before) * 1024, static_cast<long>(size))
      << "six downloads held more than one result in memory";
}

TEST_F(Hostile, SyncRequestsAreCancelledWhenTheirClientLeavesAndRefusedAtShutdown) {
  ASSERT_NO_FATAL_FAILURE(start({"--workers", "1", "--shutdown-grace", "1"}));
  // ntf by name: 1000 iterations run many seconds and stop within one iteration of a cancel
  const std::string mesh = test::noisy_octahedron_file(MeshFormat::kGlb, 6);
  auto sync_request = [&](int iterations) {
    return "POST /v1/denoise" + test::fixed_length_query(iterations) +
           " HTTP/1.1\r\nHost: t\r\nContent-Type: model/gltf-binary\r\nContent-Length: " +
           std::to_string(mesh.size()) + "\r\n\r\n" + mesh;
  };
  auto jobs_in = [&](const char* state) {
    const std::string metrics = client_->Get("/metrics")->body;
    const std::string key = std::string("meshdenoise_jobs{state=\"") + state + "\"} ";
    const std::size_t at = metrics.find(key);
    return at == std::string::npos ? -1 : std::atoi(metrics.c_str() + at + key.size());
  };
  auto wait_until = [&](auto done, double seconds) {
    const auto t = SteadyClock::now();
    while (!done() && seconds_since(t) < seconds) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    return seconds_since(t);
  };
  {  // a client that leaves while its job runs: the job is cancelled and removed, the worker is free
    test::RawConnection gone(server_->port());
    gone.send(sync_request(1000));
    ASSERT_LT(wait_until([&] { return jobs_in("running") == 1; }, 10), 10) << "the job never started";
  }
  const double cancelled_after = wait_until([&] { return jobs_in("running") == 0; }, 10);
  std::printf("a sync client that left: its running job stopped %.2f s later\n", cancelled_after);
  EXPECT_LT(cancelled_after, 2.0);
  for (const char* state : {"queued", "running", "succeeded", "failed", "cancelled"})
    EXPECT_EQ(jobs_in(state), 0) << state << ": the abandoned job was not removed";
  // One running, one queued behind it; SIGTERM: the queued one gets 503 at once, the running one
  // when the grace has run out, and the process exits within the grace and its budget after.
  test::RawConnection running(server_->port()), queued(server_->port());
  running.send(sync_request(1000));
  ASSERT_LT(wait_until([&] { return jobs_in("running") == 1; }, 10), 10);
  queued.send(sync_request(10));
  ASSERT_LT(wait_until([&] { return jobs_in("queued") == 1; }, 10), 10);
  const auto t = SteadyClock::now();
  kill(server_->pid(), SIGTERM);
  const auto refused = queued.read_response(5000);
  EXPECT_EQ(refused.status, 503) << refused.head << refused.body;
  EXPECT_NE(refused.head.find("Retry-After"), std::string::npos);
  // Stopped at the grace and given back to the queue, not run to its end: 503 as well.
  const auto stopped = running.read_response(5000);
  EXPECT_EQ(stopped.status, 503) << stopped.head << stopped.body;
  EXPECT_EQ(server_->stop(SIGTERM, 10), 0);
  std::printf(
      "SIGTERM with a running and a queued sync request: 503 for both, exit after %.2f s (grace 1 s)\n",
      seconds_since(t));
  EXPECT_LT(seconds_since(t), 1 + kExitAfterGraceSeconds);
}

}  // namespace
}  // namespace md
