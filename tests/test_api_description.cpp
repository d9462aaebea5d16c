// The API description against the real server: every route is in proto/openapi.yaml, the
// responses the other server tests saved match its schemas, the method and format tables are
// proto/tables.schema.json, and the saved results pass the Khronos validator and draco3d.
// Linked after the other API tests, so that it reads what they saved.
#include "server_test.h"

namespace md {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

TEST_F(ServerTest, EveryRouteIsInTheOpenApiDescriptionAndResponsesMatchItsSchemas) {
  ASSERT_NO_FATAL_FAILURE(start());
  auto info = client_->Get("/v1/info");
  save_sample("Info", info->body);
  save_sample("Health", body_of(client_->Get("/healthz")));
  save_sample("Health", body_of(client_->Get("/readyz")));
  const fs::path node_modules = test::source_dir() / "node_modules";
  if (test::run_command("command -v node > /dev/null") != 0 || !fs::exists(node_modules / "ajv"))
    GTEST_SKIP()
        << "node or node_modules (npm ci) missing: cannot check responses against proto/openapi.yaml";
  const fs::path routes = samples_dir() / "routes.txt";
  ASSERT_EQ(test::run_command((test::bin_dir() / "meshdenoise-server").string() + " --print-routes > " +
                              routes.string()),
            0);
  std::string out;
  const int rc = test::run_command("node " + (test::source_dir() / "tests/tools/check_openapi.mjs").string() +
                                       " " + (test::source_dir() / "proto/openapi.yaml").string() + " " +
                                       routes.string() + " " + samples_dir().string() + " 2>&1",
                                   &out);
  EXPECT_EQ(rc, 0) << out;
  std::printf("%s", out.c_str());
}

// The method and format parts of the API description are the tables': a method or format added, a parameter
// changed, fails here until the schema is written again.
TEST(ApiDescription, ProtoTablesSchemaIsTheMethodAndFormatTables) {
  std::string out;
  ASSERT_EQ(
      test::run_command((test::bin_dir() / "meshdenoise-server").string() + " --print-table-schema", &out),
      0);
  const json generated = json::parse(out);
  const json checked_in = json::parse(test::read_file(test::source_dir() / "proto" / "tables.schema.json"));
  EXPECT_TRUE(generated == checked_in)
      << "proto/tables.schema.json is not what the method table gives; write it again with\n"
         "  build/bin/meshdenoise-server --print-table-schema > proto/tables.schema.json";
}

TEST(ServerResults, PassTheKhronosValidatorAndDraco3d) {
  const fs::path dir = samples_dir();
  const fs::path tools = test::source_dir() / "tests" / "tools";
  if (test::run_command("command -v node > /dev/null") != 0 ||
      !fs::exists(test::source_dir() / "node_modules" / "gltf-validator"))
    GTEST_SKIP() << "node or node_modules (npm ci) missing: cannot validate the server's results";
  for (const char* name : {"result.glb", "result.gltf", "result_draco.glb"}) {
    ASSERT_TRUE(fs::exists(dir / name)) << name << " was not saved by the upload tests";
    std::string out;
    EXPECT_EQ(test::run_command(
                  "node " + (tools / "validate_gltf.mjs").string() + " " + (dir / name).string(), &out),
              0)
        << out;
    EXPECT_NE(out.find("\"errors\":0"), std::string::npos) << out;
  }
  for (const char* name : {"result.drc", "result_draco.glb"}) {
    std::string out;
    EXPECT_EQ(
        test::run_command("node " + (tools / "check_draco.mjs").string() + " " + (dir / name).string(), &out),
        0)
        << out;
    EXPECT_NE(out.find("\"name\":\"_FEATURE_CLASS\""), std::string::npos) << out;
  }
}

}  // namespace
}  // namespace md
