// GET /v1/jobs/{id}/preview.png against the real server (both stores): a PNG of the asked size in
// which the mesh covers a sensible share, coloured as asked; refused while the job has not
// succeeded, for bad queries and once the job is deleted.
#include "server_test.h"

#include <stb_image.h>

#include <map>
#include <memory>
#include <vector>

namespace md {
namespace {

struct Picture {
  int width = 0, height = 0;
  std::vector<unsigned char> rgb;
  // The share of pixels that are not the background (the top-left pixel's colour).
  double covered() const {
    std::size_t other = 0;
    for (std::size_t i = 0; i < rgb.size(); i += 3)
      other += rgb[i] != rgb[0] || rgb[i + 1] != rgb[1] || rgb[i + 2] != rgb[2];
    return width * height > 0 ? double(other) / (double(width) * height) : 0.0;
  }
};

Picture decode_png(const std::string& png) {
  Picture p;
  int channels = 0;
  std::unique_ptr<unsigned char, void (*)(void*)> pixels(
      stbi_load_from_memory(reinterpret_cast<const unsigned char*>(png.data()), static_cast<int>(png.size()),
                            &p.width, &p.height, &channels, 3),
      stbi_image_free);
  if (pixels) p.rgb.assign(pixels.get(), pixels.get() + std::size_t(p.width) * p.height * 3);
  return p;
}

TEST_F(ServerTest, APreviewIsAPngOfTheAskedSizeWithTheMeshInIt) {
  ASSERT_NO_FATAL_FAILURE(start());
  const std::string id = submit(test::noisy_octahedron_file(MeshFormat::kGlb, 4), MeshFormat::kGlb)["id"];
  ASSERT_EQ(wait_done(id)["state"], "succeeded");
  const std::string base = "/v1/jobs/" + id + "/preview.png";
  std::map<std::string, Picture> pictures;
  for (const char* colour : {"class", "saliency", "plain"}) {
    auto res = client_->Get((base + "?size=200&color=" + colour).c_str());
    ASSERT_TRUE(res);
    ASSERT_EQ(res->status, 200) << res->body;
    EXPECT_EQ(res->get_header_value("Content-Type"), "image/png");
    const Picture p = decode_png(res->body);
    EXPECT_EQ(p.width, 200) << colour;
    EXPECT_EQ(p.height, 200) << colour;
    // The octahedron framed by its bounding box: neither a speck nor the whole frame.
    EXPECT_GT(p.covered(), 0.15) << colour;
    EXPECT_LT(p.covered(), 0.85) << colour;
    pictures[colour] = p;
  }
  EXPECT_NE(pictures["class"].rgb, pictures["plain"].rgb) << "the classes are not drawn";
  EXPECT_NE(pictures["saliency"].rgb, pictures["plain"].rgb) << "the saliency is not drawn";
  // The default: 256 pixels, by class; drawn again from the cache, the same bytes.
  const std::string first = body_of(client_->Get(base.c_str()));
  EXPECT_EQ(decode_png(first).width, 256);
  EXPECT_EQ(body_of(client_->Get(base.c_str())), first);
  EXPECT_EQ(body_of(client_->Get((base + "?size=256&color=class").c_str())), first);
  EXPECT_EQ(decode_png(body_of(client_->Get((base + "?size=16").c_str()))).width, 16);

  for (const char* bad : {"?size=15", "?size=1025", "?size=2e2", "?size=", "?color=red", "?colour=plain"})
    expect_problem(client_->Get((base + bad).c_str()), 400,
                   std::string(bad).find("size") != std::string::npos ? "size" : "color");
  expect_problem(client_->Get((base + "?size=64&size=65").c_str()), 400, "more than once");
  expect_problem(client_->Get(("/v1/jobs/" + std::string(32, 'a') + "/preview.png").c_str()), 404, "no job");
  ASSERT_EQ(status_of(client_->Delete(("/v1/jobs/" + id).c_str())), 204);
  EXPECT_EQ(status_of(client_->Get(base.c_str())), 404);
}

TEST_F(ServerTest, APreviewWaitsForTheJobToSucceed) {
  ASSERT_NO_FATAL_FAILURE(start({"--workers", "1"}));
  const std::string id = submit(test::noisy_octahedron_file(MeshFormat::kGlb, 6, 5), MeshFormat::kGlb,
                                test::fixed_length_query(1000))["id"];
  expect_problem(client_->Get(("/v1/jobs/" + id + "/preview.png").c_str()), 409, "once it has succeeded");
  ASSERT_EQ(status_of(client_->Delete(("/v1/jobs/" + id).c_str())), 202);
  EXPECT_EQ(wait_done(id)["state"], "cancelled");
  expect_problem(client_->Get(("/v1/jobs/" + id + "/preview.png").c_str()), 409, "cancelled");
}

// Pictures of every output format, and many asked at once: each answer is a picture or a 503
// with Retry-After (the renderer's line is full), never an error or a crash.
TEST_F(ServerTest, PreviewsOfEveryOutputFormatAndManyAtOnce) {
  ASSERT_NO_FATAL_FAILURE(start());
  const std::string mesh = test::noisy_octahedron_file(MeshFormat::kGlb, 5);
  std::vector<std::string> ids;
  for (const char* output : {"?output=glb", "?output=gltf", "?output=drc", "?draco=true"})
    ids.push_back(submit(mesh, MeshFormat::kGlb, output)["id"]);
  for (const std::string& id : ids) ASSERT_EQ(wait_done(id)["state"], "succeeded");
  std::vector<std::thread> clients;
  std::vector<int> statuses(16, 0);
  std::vector<double> covered(16, 0.0);
  std::vector<std::string> retry_after(16);
  for (int i = 0; i < 16; ++i) {
    clients.emplace_back([&, i] {
      httplib::Client c("127.0.0.1", server_->port());
      c.set_read_timeout(60);
      auto res = c.Get(("/v1/jobs/" + ids[i % 4] + "/preview.png?size=" + std::to_string(300 + i)).c_str());
      statuses[i] = res ? res->status : -1;
      if (res && res->status == 200) covered[i] = decode_png(res->body).covered();
      if (res && res->status == 503) retry_after[i] = res->get_header_value("Retry-After");
    });
  }
  for (std::thread& t : clients) t.join();
  int drawn = 0;
  for (int i = 0; i < 16; ++i) {
    EXPECT_TRUE(statuses[i] == 200 || statuses[i] == 503) << i << ": " << statuses[i];
    if (statuses[i] == 503) {
      EXPECT_FALSE(retry_after[i].empty()) << i;
    }
    if (statuses[i] == 200) {
      ++drawn;
      EXPECT_GT(covered[i], 0.15) << "output " << i % 4;
    }
  }
  EXPECT_GE(drawn, 4);  // the line's four at least
  EXPECT_EQ(status_of(client_->Get("/healthz")), 200);
}

}  // namespace
}  // namespace md
