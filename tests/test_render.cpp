// The saliency a written output carries, read back (read_saliency), and the preview pictures
// drawn from it (render_preview): every output format, and the files that carry none.
#include <gtest/gtest.h>
#include <stb_image.h>

#include <memory>

#include "denoise/method_registry.h"
#include "helpers.h"
#include "io/mesh_io.h"
#include "pipeline/process.h"
#include "render/preview.h"

namespace md {
namespace {

// A denoised noisy octahedron written as `format` (Draco-compressed glTF with `draco`).
ProcessResult denoised(MeshFormat format, bool draco = false) {
  MeshDocument doc;
  doc.parts.push_back(test::add_noise(test::subdivided_octahedron(4), 0.2, 3));
  WriteOptions plain;
  plain.format = MeshFormat::kOff;
  ProcessOptions options;
  options.input_format = MeshFormat::kOff;
  options.method = method_request("ntf").value();
  options.write.format = format;
  options.write.draco = draco;
  return process(write_mesh(doc, {unscored_output(doc.parts[0].positions)}, plain).value(), options).value();
}

TEST(ReadSaliency, GivesBackWhatEveryOutputFormatStored) {
  for (const auto& [format, draco] :
       {std::pair{MeshFormat::kGlb, false}, std::pair{MeshFormat::kGltf, false},
        std::pair{MeshFormat::kGlb, true}, std::pair{MeshFormat::kDrc, false}}) {
    SCOPED_TRACE(std::string(format_name(format)) + (draco ? " (Draco)" : ""));
    const ProcessResult written = denoised(format, draco);
    const MeshDocument doc = read_mesh(written.bytes, format).value();
    ASSERT_EQ(doc.parts.size(), 1u);
    const std::optional<VertexSaliency> read = read_saliency(doc, 0);
    ASSERT_TRUE(read.has_value());
    const VertexSaliency& stored = written.outputs[0].saliency;
    ASSERT_EQ(read->classes.size(), doc.parts[0].positions.size());
    if (!draco && format != MeshFormat::kDrc) {  // Draco's encoder may reorder the vertices
      EXPECT_EQ(read->classes, stored.classes);
      for (std::size_t v = 0; v < stored.saliency.size(); ++v)
        EXPECT_EQ(read->saliency[v], stored.saliency[v].cast<float>().cast<double>()) << v;
    }
    std::size_t corners = 0;
    for (FeatureClass c : read->classes) corners += c == FeatureClass::kCorner;
    EXPECT_EQ(corners, written.summary.corner);
  }
  const ProcessResult off = denoised(MeshFormat::kOff);
  EXPECT_FALSE(read_saliency(read_mesh(off.bytes, MeshFormat::kOff).value(), 0).has_value());
}

TEST(RenderPreview, DrawsTheMeshInAPictureOfTheAskedSize) {
  const ProcessResult written = denoised(MeshFormat::kGlb);
  const MeshDocument doc = read_mesh(written.bytes, MeshFormat::kGlb).value();
  for (PreviewColour colour : {PreviewColour::kClass, PreviewColour::kSaliency, PreviewColour::kPlain}) {
    const std::string png = render_preview(doc, {120, colour}).value();
    int w = 0, h = 0, channels = 0;
    std::unique_ptr<unsigned char, void (*)(void*)> pixels(
        stbi_load_from_memory(reinterpret_cast<const unsigned char*>(png.data()), int(png.size()), &w, &h,
                              &channels, 3),
        stbi_image_free);
    ASSERT_TRUE(pixels);
    EXPECT_EQ(w, 120);
    EXPECT_EQ(h, 120);
    std::size_t background = 0;
    for (int i = 0; i < w * h; ++i)
      background += pixels.get()[3 * i] == 233 && pixels.get()[3 * i + 1] == 233;
    EXPECT_GT(background, std::size_t(w * h) / 5);      // framed with room around it
    EXPECT_LT(background, std::size_t(w * h) * 4 / 5);  // and not a speck
  }
  // A file without saliency: only plain, and a clear refusal otherwise.
  const ProcessResult off = denoised(MeshFormat::kOff);
  const MeshDocument plain = read_mesh(off.bytes, MeshFormat::kOff).value();
  EXPECT_TRUE(render_preview(plain, {64, PreviewColour::kPlain}).ok());
  EXPECT_EQ(render_preview(plain, {64, PreviewColour::kClass}).status().code(), StatusCode::kUnprocessable);
}

}  // namespace
}  // namespace md
