// GET /v1/jobs against the real server (and, in server_postgres, the PostgreSQL store): newest
// first, a page at a time, each job once, places kept while new jobs arrive; bad queries are 400.
#include "server_test.h"

#include <set>
#include <vector>

namespace md {
namespace {

TEST_F(ServerTest, JobsAreListedNewestFirstAPageAtATime) {
  ASSERT_NO_FATAL_FAILURE(start({"--workers", "1"}));
  // Every page from the first, following next_page_token; the ids in the order listed.
  const auto list_all = [this](int page_size, int* pages) {
    std::vector<std::string> ids;
    std::string query = "/v1/jobs?page_size=" + std::to_string(page_size);
    for (*pages = 0; *pages < 50; ++*pages) {
      auto res = client_->Get(query.c_str());
      if (!res || res->status != 200) {
        ADD_FAILURE() << "GET " << query << ": " << (res ? res->body : "no response");
        break;
      }
      save_sample("JobList", res->body);
      const json page = json::parse(res->body);
      EXPECT_LE(page["jobs"].size(), static_cast<std::size_t>(page_size));
      for (const json& job : page["jobs"]) ids.push_back(job["id"]);
      if (!page.contains("next_page_token")) {
        ++*pages;
        break;
      }
      query = "/v1/jobs?page_size=" + std::to_string(page_size) +
              "&page_token=" + page["next_page_token"].get<std::string>();
      EXPECT_EQ(page["links"]["next"], query);
    }
    return ids;
  };
  const json empty = json::parse(body_of(client_->Get("/v1/jobs")));
  EXPECT_EQ(empty, json({{"jobs", json::array()}})) << empty;
  std::vector<std::string> submitted;
  const std::string mesh = test::noisy_octahedron_file(MeshFormat::kGlb, 2);
  for (int i = 0; i < 7; ++i) {
    submitted.push_back(submit(mesh, MeshFormat::kGlb, "?iterations=1")["id"]);
    std::this_thread::sleep_for(
        std::chrono::milliseconds(3));  // the order is by creation, to the millisecond
  }
  for (const std::string& id : submitted) ASSERT_EQ(wait_done(id)["state"], "succeeded");
  const std::vector<std::string> newest_first(submitted.rbegin(), submitted.rend());
  int pages = 0;
  EXPECT_EQ(list_all(3, &pages), newest_first);
  EXPECT_EQ(pages, 3);
  EXPECT_EQ(list_all(7, &pages), newest_first);
  EXPECT_EQ(pages, 1);
  // Each listed job is the resource GET /v1/jobs/{id} gives.
  const json first = json::parse(body_of(client_->Get("/v1/jobs?page_size=1")));
  EXPECT_EQ(first["jobs"][0], json::parse(body_of(client_->Get(("/v1/jobs/" + submitted.back()).c_str()))));

  // A job submitted between two pages goes to the front; the next page goes on where it was.
  const json page1 = json::parse(body_of(client_->Get("/v1/jobs?page_size=4")));
  const std::string later = submit(mesh, MeshFormat::kGlb, "?iterations=1")["id"];
  const json page2 = json::parse(body_of(client_->Get(
      ("/v1/jobs?page_size=4&page_token=" + page1["next_page_token"].get<std::string>()).c_str())));
  std::vector<std::string> seen;
  for (const json* page : {&page1, &page2})
    for (const json& job : (*page)["jobs"]) seen.push_back(job["id"]);
  EXPECT_EQ(seen, newest_first);
  EXPECT_FALSE(page2.contains("next_page_token")) << page2;
  EXPECT_EQ(json::parse(body_of(client_->Get("/v1/jobs?page_size=1")))["jobs"][0]["id"], later);
  wait_done(later);

  // A deleted job is no longer listed.
  EXPECT_EQ(status_of(client_->Delete(("/v1/jobs/" + submitted[3]).c_str())), 204);
  const std::vector<std::string> listed = list_all(100, &pages);
  EXPECT_EQ(std::set<std::string>(listed.begin(), listed.end()).count(submitted[3]), 0u);
  EXPECT_EQ(listed.size(), submitted.size());  // 7 - 1 + the later one
}

TEST_F(ServerTest, AListingQueryThatIsNotOneIs400) {
  ASSERT_NO_FATAL_FAILURE(start());
  for (const char* size : {"0", "101", "-1", "ten", "1e2", "", "0020x"})
    expect_problem(client_->Get((std::string("/v1/jobs?page_size=") + size).c_str()), 400, "page_size");
  const std::string id(32, 'a');
  for (const std::string& token : {std::string("x"), "12." + id.substr(1), "." + id, "12x." + id, id,
                                   "99999999999999999999." + id, "9999999999999999999." + id})
    expect_problem(client_->Get(("/v1/jobs?page_token=" + token).c_str()), 400, "page_token");
  expect_problem(client_->Get("/v1/jobs?page_size=2&page_size=3"), 400, "more than once");
  expect_problem(client_->Get("/v1/jobs?pagesize=2"), 400, "page_size and page_token");
  // A well-formed token of no job lists what comes after its place.
  EXPECT_EQ(status_of(client_->Get(("/v1/jobs?page_token=1." + id).c_str())), 200);
}

}  // namespace
}  // namespace md
