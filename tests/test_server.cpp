// The real server binary on a loopback port, driven by cpp-httplib's client as a pipeline
// would: uploads in every format, polling, SSE, results, cancellation, errors, a full queue,
// concurrency, restart after kill -9, SIGTERM, and the OpenAPI description.
// (md headers first: httplib.h's <resolv.h> breaks Eigen when included before it.)
#include "denoise/method_registry.h"
#include "helpers.h"
#include "io/draco_codec.h"
#include "io/gltf_model.h"
#include "io/mesh_io.h"
#include "server_test.h"

#include <gtest/gtest.h>
#include <httplib.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <map>
#include <thread>

namespace md {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct SamplesFolder : ::testing::Environment {
  void SetUp() override {
    // The server may answer 413 and close while a client is still sending; like curl, the
    // tests take that as EPIPE from send(), not as a process-killing SIGPIPE.
    signal(SIGPIPE, SIG_IGN);
    fs::remove_all(samples_dir());
    fs::create_directories(samples_dir());
  }
  void TearDown() override { fs::remove_all(samples_dir()); }
};
const auto* const kSamplesFolder = ::testing::AddGlobalTestEnvironment(new SamplesFolder);

TEST_F(ServerTest, UploadsInEveryFormatFinishWithSaliencyAndTheSameVertexCount) {
  ASSERT_NO_FATAL_FAILURE(start());
  for (MeshFormat f : {MeshFormat::kGlb, MeshFormat::kGltf, MeshFormat::kDrc}) {
    const json job = submit(test::noisy_octahedron_file(f), f);
    const std::string id = job["id"];
    EXPECT_EQ(id.size(), 32u);
    // The event stream, read to its end, finishes with the terminal event.
    std::string events;
    auto sse = client_->Get(("/v1/jobs/" + id + "/events").c_str(), [&](const char* d, size_t n) {
      events.append(d, n);
      return true;
    });
    ASSERT_TRUE(sse);
    EXPECT_NE(events.find("event: succeeded\n"), std::string::npos) << events.substr(0, 500);
    const json done = wait_done(id);
    ASSERT_EQ(done["state"], "succeeded") << done.dump();
    EXPECT_EQ(done["progress"], 1.0);
    EXPECT_EQ(done["statistics"]["vertices"], 258);
    auto res = client_->Get(("/v1/jobs/" + id + "/result").c_str());
    ASSERT_TRUE(res);
    ASSERT_EQ(res->status, 200);
    EXPECT_EQ(res->get_header_value("Content-Type"), type_of(f));
    EXPECT_NE(res->get_header_value("Content-Disposition").find(id), std::string::npos);
    auto doc = read_mesh(res->body, f);
    ASSERT_TRUE(doc.ok()) << doc.status().message();
    EXPECT_EQ(doc.value().parts[0].vertex_count(), 258u);
    std::vector<std::string> names;
    if (auto* g = dynamic_cast<const GltfState*>(doc.value().state.get()))
      for (const RawAttribute& a : g->refs[0].attributes) names.push_back(a.semantic);
    if (auto* d = dynamic_cast<const DracoState*>(doc.value().state.get()))
      for (const RawAttribute& a : d->attributes) names.push_back(a.semantic);
    for (const char* want : {"_SALIENCY", "_FEATURE_CLASS", "_PRINCIPAL_DIR"})
      EXPECT_NE(std::find(names.begin(), names.end(), want), names.end()) << want << " in " << format_name(f);
    test::write_file(samples_dir() / (std::string("result.") + format_name(f)), res->body);
  }
}

TEST_F(ServerTest, MultipartUploadWithFormParametersAndDracoOutput) {
  ASSERT_NO_FATAL_FAILURE(start());
  httplib::MultipartFormDataItems items = {
      {"file", test::noisy_octahedron_file(MeshFormat::kGlb), "scan.glb", "application/octet-stream"},
      {"iterations", "7", "", ""},
      {"draco", "true", "", ""}};
  auto res = client_->Post("/v1/jobs", items);
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 202) << res->body;
  const json job = json::parse(res->body);
  EXPECT_EQ(job["parameters"]["method"], "adaptive");  // the default
  EXPECT_EQ(job["parameters"]["iterations"], 7);
  EXPECT_EQ(job["parameters"]["draco"], true);
  const json done = wait_done(job["id"]);
  EXPECT_EQ(done["state"], "succeeded");
  EXPECT_EQ(done["statistics"]["iterations"], 7);
  auto result = client_->Get(("/v1/jobs/" + done["id"].get<std::string>() + "/result").c_str());
  ASSERT_TRUE(result);
  // The legend beside the saliency names the method that made it (the GLB's JSON chunk is text).
  EXPECT_NE(result->body.find(R"("method":"adaptive")"), std::string::npos);
  test::write_file(samples_dir() / "result_draco.glb", result->body);
}

TEST_F(ServerTest, ErrorsAreProblemDocumentsThatSayWhatToFix) {
  ASSERT_NO_FATAL_FAILURE(start({"--max-upload-bytes", "200000"}));
  const std::string glb = test::noisy_octahedron_file(MeshFormat::kGlb);
  expect_problem(client_->Post("/v1/jobs", glb, "text/plain"), 415, "unsupported content type");
  expect_problem(client_->Post("/v1/jobs?iterations=5000", glb, "model/gltf-binary"), 422, "iterations");
  expect_problem(client_->Post("/v1/jobs?crease_angle=abc", glb, "model/gltf-binary"), 422, "crease_angle");
  expect_problem(client_->Post("/v1/jobs?colour=red", glb, "model/gltf-binary"), 422, "unknown parameter");
  expect_problem(client_->Post("/v1/jobs?method=median", glb, "model/gltf-binary"), 422, "bilateral-normal");
  expect_problem(client_->Post("/v1/jobs", "not glTF at all", "model/gltf-binary"), 400,
                 "magic 'glTF' is missing");
  expect_job_fails("glTF but not really", "model/gltf-binary", 400, "GLB");
  expect_problem(client_->Post("/v1/jobs", std::string(300000, 'x'), "model/gltf-binary"), 413,
                 "larger than the limit");
  expect_problem(client_->Get("/v1/jobs/0123456789abcdef0123456789abcdef"), 404, "no job");
  expect_problem(client_->Get("/v1/jobs/..%2F..%2Fetc"), 404, "no ");  // never a path from client text
  expect_problem(client_->Get("/v1/nothing"), 404, "no route");
  const std::string lines = "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  const std::string pointless =
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n";
  expect_job_fails(pointless, "model/x-ply", 422, "no triangle");
  EXPECT_EQ(submit(lines, MeshFormat::kOff)["parameters"]["output"], "glb");
  // A job still running (1000 iterations on 2k triangles take a second) has no result yet.
  const json job = submit(test::noisy_octahedron_file(MeshFormat::kGlb, 4), MeshFormat::kGlb,
                          test::fixed_length_query(1000));
  expect_problem(client_->Get(("/v1/jobs/" + job["id"].get<std::string>() + "/result").c_str()), 409, "");
  EXPECT_EQ(status_of(client_->Delete(("/v1/jobs/" + job["id"].get<std::string>()).c_str())), 202);
  // Chunked and gzip bodies meet the same limit, counted after decoding.
  httplib::Client raw("127.0.0.1", server_->port());
  auto chunked = raw.Post(
      "/v1/jobs",
      [](size_t offset, httplib::DataSink& sink) {
        static const std::string block(50000, 'y');
        if (offset < 400000) {
          sink.write(block.data(), block.size());
        } else {
          sink.done();
        }
        return true;
      },
      "model/gltf-binary");
  expect_problem(chunked, 413, "larger than");
  httplib::Client gzip("127.0.0.1", server_->port());
  gzip.set_compress(true);  // 400 kB of zeros travel as ~400 bytes
  expect_problem(gzip.Post("/v1/jobs", std::string(400000, '\0'), "model/gltf-binary"), 413,
                 "after decompression");
}

TEST_F(ServerTest, EveryMethodRunsAsAJob) {
  ASSERT_NO_FATAL_FAILURE(start());
  for (const MethodSpec* spec : all_methods()) {
    const std::string& method = spec->name;
    const json job =
        submit(test::noisy_octahedron_file(MeshFormat::kGlb), MeshFormat::kGlb, "?method=" + method);
    EXPECT_EQ(job["parameters"]["method"], method);
    const json done = wait_done(job["id"]);
    EXPECT_EQ(done["state"], "succeeded") << method << done.dump();
    EXPECT_EQ(done["statistics"]["vertices"], 258) << method;
  }
}

// A value of `p` other than its default, inside its range: a step towards the middle.
double other_value(const ParamSpec& p) {
  if (p.type == ParamType::kInteger)
    return p.default_value + 1 <= p.max ? p.default_value + 1 : p.default_value - 1;
  const double v = p.default_value == 0 ? 0.5 * (p.min + p.max) : 0.9 * p.default_value;
  return check_param(p, v).ok() ? v : 0.5 * (p.min + p.max);
}

std::string number(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// Every parameter of every method is a query field named as in the table; the job runs the
// pipeline the CLI runs, so its result is the CLI's output file byte for byte.
TEST_F(ServerTest, EveryParameterOfEveryMethodIsSetOverHttpAndTheResultIsTheCliOutput) {
  ASSERT_NO_FATAL_FAILURE(start());
  const fs::path dir = test::make_temp_dir("cli_vs_server");
  const std::string mesh = test::noisy_octahedron_file(MeshFormat::kGlb);
  test::write_file(dir / "in.glb", mesh);
  for (const MethodSpec* m : all_methods()) {
    std::string query = "?method=" + m->name, flags = " --method " + m->name;
    std::map<std::string, double> chosen;
    for (const ParamSpec& p : m->params) {
      chosen[p.name] = p.name == "iterations" ? 3 : other_value(p);
      query += "&" + p.name + "=" + number(chosen[p.name]);
      std::string flag = p.name;
      std::replace(flag.begin(), flag.end(), '_', '-');
      flags += " --" + flag + " " + number(chosen[p.name]);
    }
    const json job = submit(mesh, MeshFormat::kGlb, query);
    for (const auto& [name, value] : chosen)
      EXPECT_DOUBLE_EQ(job["parameters"][name].get<double>(), value) << m->name << " " << name;
    const json done = wait_done(job["id"]);
    ASSERT_EQ(done["state"], "succeeded") << m->name << " " << done.dump();
    for (const std::string& stage : m->stages)
      EXPECT_TRUE(done["statistics"]["seconds"].contains(stage)) << stage;
    auto res = client_->Get(("/v1/jobs/" + job["id"].get<std::string>() + "/result").c_str());
    ASSERT_TRUE(res && res->status == 200);
    const fs::path out = dir / (m->name + ".glb");
    ASSERT_EQ(test::run_command((test::bin_dir() / "meshdenoise").string() + " -q" + flags + " " +
                                (dir / "in.glb").string() + " " + out.string()),
              0)
        << flags;
    EXPECT_TRUE(test::read_file(out) == res->body)
        << m->name << ": the server's result differs from the CLI's output";
  }
  expect_problem(client_->Post("/v1/jobs?method=ntf&sigma_s=0.3", mesh, "model/gltf-binary"), 422,
                 "sigma_s is one of adaptive, bilateral-normal, fnf, guided-normal, not of method ntf");
  expect_problem(client_->Post("/v1/jobs?method=taubin&mu=-0.1", mesh, "model/gltf-binary"), 422,
                 "mu < -lambda");
  fs::remove_all(dir);
}

TEST_F(ServerTest, EveryExternalTestFileGetsASuccessOrAProblemAndTheServerStaysUp) {
  if (test::shared_dir().empty()) GTEST_SKIP() << "../shared is absent: skipping the external-file sweep";
  ASSERT_NO_FATAL_FAILURE(start({"--queue-size", "512"}));
  std::map<int, int> answers;
  int files = 0;
  std::vector<std::string> accepted;
  for (const auto& entry : fs::recursive_directory_iterator(test::shared_dir() / "data" / "external")) {
    const auto format = entry.is_regular_file() ? format_from_extension(entry.path().string()) : std::nullopt;
    if (!format) continue;
    ++files;
    auto res = client_->Post("/v1/jobs?iterations=1", test::read_file(entry.path()), type_of(*format));
    ASSERT_TRUE(res) << entry.path() << ": the server did not answer";
    ++answers[res->status];
    if (res->status == 202) {
      accepted.push_back(json::parse(res->body)["id"]);
      continue;
    }
    EXPECT_TRUE(res->status >= 400 && res->status < 500) << entry.path() << " -> " << res->status;
    EXPECT_EQ(res->get_header_value("Content-Type"), "application/problem+json") << entry.path();
    EXPECT_FALSE(json::parse(res->body)["detail"].get<std::string>().empty()) << entry.path();
  }
  // The worker reads each accepted file: it succeeds, or fails with a problem of the client's making.
  int succeeded = 0;
  std::map<int, int> failures;
  for (const std::string& id : accepted) {
    const json done = wait_done(id);
    if (done["state"] == "succeeded") {
      ++succeeded;
      continue;
    }
    EXPECT_EQ(done["state"], "failed") << done.dump();
    const int status = done["error"].value("status", 0);
    EXPECT_TRUE(status >= 400 && status < 500) << done.dump();
    EXPECT_FALSE(done["error"].value("detail", "").empty()) << done.dump();
    ++failures[status];
  }
  EXPECT_EQ(status_of(client_->Get("/healthz")), 200);
  std::printf("%d files: at upload", files);
  for (const auto& [status, n] : answers) std::printf(" %d x %d", n, status);
  std::printf("; of the %zu accepted, %d succeeded and", accepted.size(), succeeded);
  for (const auto& [status, n] : failures) std::printf(" %d failed %d", n, status);
  std::printf("\n");
  EXPECT_GT(files, 150);
  EXPECT_GT(succeeded, 20);
  const fs::path probes = test::shared_dir() / "data" / "external" / "generated-probes";
  expect_job_fails(test::read_file(probes / "evil_abs_uri.gltf"), "model/gltf+json", 415, "external file");
  expect_job_fails(test::read_file(probes / "evil_draco.gltf"), "model/gltf+json", 400, "bufferView 99");
}

TEST_F(ServerTest, FinishedJobsExpireAfterTheRetention) {
  ASSERT_NO_FATAL_FAILURE(start({"--retention", "1"}));
  const json job = submit(test::noisy_octahedron_file(MeshFormat::kGlb), MeshFormat::kGlb);
  ASSERT_EQ(wait_done(job["id"])["state"], "succeeded");
  const std::string path = "/v1/jobs/" + job["id"].get<std::string>();
  int status = 200;
  for (int i = 0; i < 100 && status == 200; ++i) {  // the janitor runs every second at this retention
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    status = status_of(client_->Get(path.c_str()));
  }
  EXPECT_EQ(status, 404);
  // The store forgets the job first and deletes its folder after (so that no read finds a job
  // whose files are gone): the 404 can come a moment before the folder goes.
  const fs::path folder = data_ / "jobs" / job["id"].get<std::string>();
  for (int i = 0; i < 100 && fs::exists(folder); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_FALSE(fs::exists(folder));
}

TEST_F(ServerTest, ApiKeyIsRequiredExceptOnProbes) {
  ASSERT_NO_FATAL_FAILURE(start({"--api-key", "s3cret"}));
  expect_problem(client_->Get("/v1/info"), 401, "API key");
  EXPECT_EQ(status_of(client_->Get("/healthz")), 200);
  EXPECT_EQ(status_of(client_->Get("/readyz")), 200);
  EXPECT_EQ(status_of(client_->Get("/metrics")), 200);
  httplib::Headers wrong = {{"Authorization", "Bearer nope"}};
  expect_problem(client_->Get("/v1/info", wrong), 401, "API key");
  httplib::Headers bearer = {{"Authorization", "Bearer s3cret"}}, header = {{"X-API-Key", "s3cret"}};
  auto info = client_->Get("/v1/info", bearer);
  ASSERT_EQ(info->status, 200);
  save_sample("Info", info->body);
  EXPECT_EQ(json::parse(info->body)["auth"], "api-key");
  EXPECT_EQ(status_of(client_->Get("/v1/info", header)), 200);
}

TEST_F(ServerTest, CancelStopsARunningJobAndDeleteRemovesAFinishedOne) {
  ASSERT_NO_FATAL_FAILURE(start({"--workers", "1"}));
  const std::string big =
      test::noisy_octahedron_file(MeshFormat::kGlb, 6, 3);  // 16,386 vertices, 1000 iterations
  const json job = submit(big, MeshFormat::kGlb, test::fixed_length_query(1000));
  const std::string id = job["id"];
  for (int i = 0; i < 500; ++i) {
    if (json::parse(body_of(client_->Get(("/v1/jobs/" + id).c_str())))["state"] == "running") break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const auto t0 = std::chrono::steady_clock::now();
  auto del = client_->Delete(("/v1/jobs/" + id).c_str());
  ASSERT_EQ(del->status, 202);
  const json done = wait_done(id, 10);
  EXPECT_EQ(done["state"], "cancelled");
  EXPECT_LT(done["iteration"].get<int>(), 1000);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 2.0);
  EXPECT_EQ(status_of(client_->Delete(("/v1/jobs/" + id).c_str())), 204);
  EXPECT_EQ(status_of(client_->Get(("/v1/jobs/" + id).c_str())), 404);
  EXPECT_FALSE(fs::exists(data_ / "jobs" / id));
}

TEST_F(ServerTest, AFullQueueAnswers503WithRetryAfter) {
  ASSERT_NO_FATAL_FAILURE(start({"--workers", "1", "--queue-size", "1"}));
  const std::string big = test::noisy_octahedron_file(MeshFormat::kGlb, 6, 4);
  const json running = submit(big, MeshFormat::kGlb, test::fixed_length_query(1000));
  for (int i = 0;
       i < 500 && json::parse(body_of(client_->Get(
                      ("/v1/jobs/" + running["id"].get<std::string>()).c_str())))["state"] != "running";
       ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  const json queued = submit(big, MeshFormat::kGlb);
  EXPECT_EQ(queued["queue_position"], 0);
  auto refused = client_->Post("/v1/jobs", big, "model/gltf-binary");
  expect_problem(refused, 503, "queue is full");
  EXPECT_FALSE(refused->get_header_value("Retry-After").empty());
  EXPECT_EQ(status_of(client_->Get("/readyz")), 503);
  client_->Delete(("/v1/jobs/" + running["id"].get<std::string>()).c_str());
  client_->Delete(("/v1/jobs/" + queued["id"].get<std::string>()).c_str());
}

TEST_F(ServerTest, SixteenConcurrentClientsAllGetCorrectResults) {
  ASSERT_NO_FATAL_FAILURE(start({"--queue-size", "32"}));
  std::vector<std::thread> clients;
  std::vector<std::string> failures(16);
  for (int c = 0; c < 16; ++c) {
    clients.emplace_back([&, c] {
      httplib::Client client("127.0.0.1", server_->port());
      client.set_connection_timeout(5);
      client.set_read_timeout(30);
      const std::string body = test::noisy_octahedron_file(MeshFormat::kGlb, 3, 100 + c);
      auto res = client.Post("/v1/jobs", body, "model/gltf-binary");
      if (!res || res->status != 202) {
        failures[c] = "submit: " + (res ? res->body : httplib::to_string(res.error()));
        return;
      }
      const std::string id = json::parse(res->body)["id"];
      std::string state;
      for (int i = 0; i < 3000 && state != "succeeded"; ++i) {
        auto s = client.Get(("/v1/jobs/" + id).c_str());
        if (s) state = json::parse(s->body)["state"];
        if (state != "succeeded") std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
      auto r = client.Get(("/v1/jobs/" + id + "/result").c_str());
      if (!r || r->status != 200) {
        failures[c] = "result (" + state + "): " + (r ? r->body : httplib::to_string(r.error()));
        return;
      }
      auto doc = read_mesh(r->body, MeshFormat::kGlb);
      if (!doc.ok() || doc.value().parts[0].vertex_count() != 258) failures[c] = "wrong result";
    });
  }
  for (std::thread& t : clients) t.join();
  for (int c = 0; c < 16; ++c) EXPECT_EQ(failures[c], "") << "client " << c;
}

// A client that retries a submission (its connection dropped before the answer) gets the job
// its first attempt made: one job per Idempotency-Key, across concurrent retries and restarts.
TEST_F(ServerTest, AnIdempotencyKeyGivesOneJobAndRefusesADifferentRequest) {
  ASSERT_NO_FATAL_FAILURE(start({"--workers", "1"}));
  const std::string mesh = test::noisy_octahedron_file(MeshFormat::kGlb);
  auto post = [&](const std::string& body, const std::string& key, const std::string& query = "") {
    httplib::Headers headers = {{"Idempotency-Key", key}};
    return client_->Post(("/v1/jobs" + query).c_str(), headers, body, "model/gltf-binary");
  };
  auto first = post(mesh, "scan-0042");
  ASSERT_TRUE(first && first->status == 202) << (first ? first->body : "no answer");
  const std::string id = json::parse(first->body)["id"];
  auto again = post(mesh, "scan-0042");
  ASSERT_TRUE(again);
  EXPECT_EQ(again->status, 200) << again->body;
  EXPECT_EQ(json::parse(again->body)["id"], id);
  EXPECT_EQ(again->get_header_value("Location"), "/v1/jobs/" + id);
  save_sample("Job", again->body);
  expect_problem(post(test::noisy_octahedron_file(MeshFormat::kGlb, 3, 7), "scan-0042"), 422,
                 "different request");
  expect_problem(post(mesh, "scan-0042", "?iterations=5"), 422, "different request");
  expect_problem(post(mesh, std::string(256, 'k')), 400, "Idempotency-Key must be");
  expect_problem(post(mesh, "two words"), 400, "Idempotency-Key must be");
  // Eight retries at once with a new key: one job, one 202, seven 200s naming it.
  std::vector<std::thread> racers;
  std::vector<int> statuses(8);
  std::vector<std::string> ids(8);
  for (int i = 0; i < 8; ++i)
    racers.emplace_back([&, i] {
      httplib::Client c("127.0.0.1", server_->port());
      auto res = c.Post("/v1/jobs", {{"Idempotency-Key", "race"}}, mesh, "model/gltf-binary");
      if (!res) return;
      statuses[i] = res->status;
      if (res->status < 300) ids[i] = json::parse(res->body)["id"];
    });
  for (auto& t : racers) t.join();
  EXPECT_EQ(std::count(statuses.begin(), statuses.end(), 202), 1);
  EXPECT_EQ(std::count(statuses.begin(), statuses.end(), 200), 7);
  EXPECT_EQ(std::count(ids.begin(), ids.end(), ids[0]), 8);
  ASSERT_EQ(wait_done(id)["state"], "succeeded");
  // The key outlives a restart; once its job is deleted, the key makes a new one.
  server_->stop(SIGKILL);
  ASSERT_NO_FATAL_FAILURE(restart({"--workers", "1"}));
  auto after_restart = post(mesh, "scan-0042");
  ASSERT_TRUE(after_restart);
  EXPECT_EQ(after_restart->status, 200);
  EXPECT_EQ(json::parse(after_restart->body)["id"], id);
  EXPECT_EQ(status_of(client_->Delete(("/v1/jobs/" + id).c_str())), 204);
  auto fresh = post(mesh, "scan-0042");
  ASSERT_TRUE(fresh);
  EXPECT_EQ(fresh->status, 202);
  EXPECT_NE(json::parse(fresh->body)["id"], id);
}

TEST_F(ServerTest, RestartAfterKill9ServesFinishedResultsAndRunsInterruptedJobsAgain) {
  ASSERT_NO_FATAL_FAILURE(start({"--workers", "1", "--lease-seconds", "3"}));
  const json finished = submit(test::noisy_octahedron_file(MeshFormat::kGlb), MeshFormat::kGlb);
  ASSERT_EQ(wait_done(finished["id"])["state"], "succeeded");
  const std::string result_before =
      body_of(client_->Get(("/v1/jobs/" + finished["id"].get<std::string>() + "/result").c_str()));
  const json running = submit(test::noisy_octahedron_file(MeshFormat::kGlb, 6, 5), MeshFormat::kGlb,
                              test::fixed_length_query(1000));
  const json queued = submit(test::noisy_octahedron_file(MeshFormat::kGlb), MeshFormat::kGlb);
  for (int i = 0;
       i < 500 && json::parse(body_of(client_->Get(
                      ("/v1/jobs/" + running["id"].get<std::string>()).c_str())))["state"] != "running";
       ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  server_->stop(SIGKILL);

  ASSERT_NO_FATAL_FAILURE(restart({"--workers", "1", "--lease-seconds", "3"}));
  auto again = client_->Get(("/v1/jobs/" + finished["id"].get<std::string>() + "/result").c_str());
  ASSERT_EQ(again->status, 200);
  EXPECT_EQ(again->body, result_before);  // byte-identical
  // The job the kill cut off runs again from its stored input: its second attempt.
  const std::string running_path = "/v1/jobs/" + running["id"].get<std::string>();
  // (The disk store queues it again as it opens; the database store when its lease runs out.)
  json interrupted;
  for (int i = 0; i < 300; ++i) {
    interrupted = json::parse(body_of(client_->Get(running_path.c_str())));
    if (interrupted["attempts"] == 2) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  EXPECT_EQ(interrupted["state"], "running") << interrupted;
  EXPECT_EQ(interrupted["attempts"], 2) << interrupted;
  EXPECT_EQ(status_of(client_->Get((running_path + "/result").c_str())), 409);
  EXPECT_EQ(status_of(client_->Delete(running_path.c_str())), 202);
  EXPECT_EQ(wait_done(running["id"])["state"], "cancelled");
  EXPECT_EQ(wait_done(queued["id"])["state"], "succeeded");  // re-queued and run
}

TEST_F(ServerTest, SigtermDrainsAndExitsZero) {
  ASSERT_NO_FATAL_FAILURE(start());
  EXPECT_EQ(status_of(client_->Get("/readyz")), 200);
  const json job = submit(test::noisy_octahedron_file(MeshFormat::kGlb), MeshFormat::kGlb);
  EXPECT_EQ(server_->stop(SIGTERM, 40), 0);
  // Every job that was accepted is finished or recorded, never lost.
  const json record =
      json::parse(test::read_file(data_ / "jobs" / job["id"].get<std::string>() / "job.json"));
  EXPECT_TRUE(record["state"] == "succeeded" || record["state"] == "queued" || record["state"] == "failed")
      << record;
}

}  // namespace
}  // namespace md
