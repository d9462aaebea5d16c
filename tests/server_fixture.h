// A GoogleTest fixture owning one real server process (server_process.h) and a cpp-httplib
// client to it; the server's log is printed when a test fails. Include after the md headers
// (httplib.h's <resolv.h> breaks Eigen when included before it).
#pragma once

#include <gtest/gtest.h>
#include <httplib.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "postgres_server.h"
#include "server_process.h"

namespace md::test {

class ServerFixture : public ::testing::Test {
 protected:
  // Starts the server with `args` on `data` (default: a fresh temporary folder, removed after
  // the test; a given folder is left in place, and the server's log goes beside it, not in it).
  // With MESHDENOISE_TEST_BACKEND=postgres, the server keeps its jobs in a fresh database of
  // the test PostgreSQL server instead (the same tests, the other store).
  void start(std::vector<std::string> args = {}, std::filesystem::path data = {}) {
    owns_data_ = data.empty();
    data_ = owns_data_ ? make_temp_dir("server") : data;
    if (testing_postgres() && database_url_.empty()) {
      PostgresServer& postgres = PostgresServer::shared();
      ASSERT_TRUE(postgres.running()) << postgres.error();
      database_url_ = postgres.create_database();
      ASSERT_FALSE(database_url_.empty()) << "cannot create a test database";
    }
    restart(args);
  }
  // A new server process on the same store (after the last one was stopped).
  void restart(std::vector<std::string> args = {}) {
    if (!database_url_.empty()) args.insert(args.end(), {"--database-url", database_url_});
    server_ = std::make_unique<ServerProcess>(data_, args);
    ASSERT_TRUE(server_->running()) << server_->log();
    client_ = std::make_unique<httplib::Client>("127.0.0.1", server_->port());
    client_->set_read_timeout(60);
  }
  void TearDown() override {
    if (HasFailure() && server_) std::printf("--- server log ---\n%s", server_->log().c_str());
    client_.reset();
    server_.reset();
    std::error_code ec;
    if (owns_data_) std::filesystem::remove_all(data_, ec);
    std::filesystem::remove(data_.string() + ".log", ec);
    std::filesystem::remove(data_.string() + ".out", ec);
  }

  std::filesystem::path data_;
  std::string database_url_;  // set when testing the PostgreSQL store
  bool owns_data_ = true;
  std::unique_ptr<ServerProcess> server_;
  std::unique_ptr<httplib::Client> client_;
};

}  // namespace md::test
