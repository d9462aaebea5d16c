// What the API tests share (test_server.cpp, test_server_listing.cpp, test_api_description.cpp):
// the ServerTest fixture with its submit/wait/problem helpers, and the folder of responses the
// tests save for the schema and validator checks (emptied once per run by test_server.cpp).
// Include it after any other md header (httplib.h's <resolv.h> breaks Eigen when included before it).
#pragma once

// clang-format off: the md headers before httplib.h
#include "helpers.h"
#include "io/mesh_io.h"
#include "server_fixture.h"
// clang-format on

#include <gtest/gtest.h>
#include <httplib.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>

namespace md {

namespace fs = std::filesystem;
using nlohmann::json;

inline const char* type_of(MeshFormat f) { return content_type(f); }

// Responses and results the tests save for the schema and validator checks: one folder per run,
// emptied before the first test and removed after the last.
inline fs::path samples_dir() {
  static const fs::path dir =
      fs::temp_directory_path() / ("meshdenoise_api_samples_" + std::to_string(getpid()));
  return dir;
}

// Body and status of a response; a missing response (no connection) fails the test instead of crashing it.
inline std::string body_of(const httplib::Result& r) {
  if (!r) ADD_FAILURE() << "no response: " << httplib::to_string(r.error());
  return r ? r->body : std::string("{}");
}
inline int status_of(const httplib::Result& r) {
  if (!r) ADD_FAILURE() << "no response: " << httplib::to_string(r.error());
  return r ? r->status : -1;
}

class ServerTest : public test::ServerFixture {
 protected:
  json submit(const std::string& body, MeshFormat f, const std::string& query = "") {
    auto res = client_->Post(("/v1/jobs" + query).c_str(), body, type_of(f));
    EXPECT_TRUE(res) << "no answer";
    if (!res) return {};
    EXPECT_EQ(res->status, 202) << res->body;
    EXPECT_EQ(res->get_header_value("Location"), "/v1/jobs/" + json::parse(res->body).value("id", ""));
    save_sample("Job", res->body);
    return json::parse(res->body);
  }
  // Polls until a terminal state; checks that progress never decreases.
  json wait_done(const std::string& id, double max_seconds = 60) {
    double last = -1;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(max_seconds);
    while (std::chrono::steady_clock::now() < deadline) {
      auto res = client_->Get(("/v1/jobs/" + id).c_str());
      if (!res || res->status != 200) return {};
      const json j = json::parse(res->body);
      EXPECT_GE(j["progress"].get<double>(), last) << "progress went down";
      last = j["progress"];
      const std::string state = j["state"];
      if (state != "queued" && state != "running") {
        save_sample("Job", res->body);
        return j;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    ADD_FAILURE() << "job " << id << " did not finish in " << max_seconds << " s";
    return {};
  }
  void save_sample(const std::string& schema, const std::string& body) {
    static int n = 0;
    const fs::path dir = samples_dir();
    test::write_file(dir / (schema + "." + std::to_string(++n) + ".json"), body);
  }
  void expect_problem(const httplib::Result& res, int status, const std::string& words) {
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, status) << res->body;
    EXPECT_EQ(res->get_header_value("Content-Type"), "application/problem+json");
    const json p = json::parse(res->body);
    EXPECT_EQ(p["status"], status);
    EXPECT_NE(p["detail"].get<std::string>().find(words), std::string::npos) << p["detail"];
    save_sample("Problem", res->body);
  }
  // An upload that passes the connection thread's look at its first bytes but that the worker
  // cannot read: the job fails with the problem, and POST /v1/denoise answers with it.
  void expect_job_fails(const std::string& body, const std::string& type, int status,
                        const std::string& words) {
    auto res = client_->Post("/v1/jobs", body, type);
    ASSERT_TRUE(res);
    ASSERT_EQ(res->status, 202) << res->body;
    const json done = wait_done(json::parse(res->body)["id"]);
    EXPECT_EQ(done["state"], "failed") << done.dump();
    EXPECT_EQ(done["error"]["status"], status) << done.dump();
    EXPECT_NE(done["error"]["detail"].get<std::string>().find(words), std::string::npos) << done.dump();
    expect_problem(client_->Post("/v1/denoise", body, type), status, words);
  }
};

}  // namespace md
