// Readers and writers: round trips keep vertices, triangles, UVs and saliency; bad input gets
// a status, never a crash (every truncation of small files is tried).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <map>

#include "helpers.h"
#include "io/draco_codec.h"
#include "io/gltf_model.h"
#include "io/mesh_io.h"
#include "io/simple_formats.h"
#include "pipeline/denoise_document.h"

namespace md {
namespace {

MeshDocument document_of(const TriMesh& mesh) {
  MeshDocument doc;
  doc.parts.push_back(mesh);
  return doc;
}

DocumentResult denoise(const MeshDocument& doc, int iterations = 5) {
  auto r = denoise_document(doc, method_request("ntf", {{"iterations", iterations}}).value(), {});
  EXPECT_TRUE(r.ok()) << r.status().message();
  return std::move(r).value();
}

const RawAttribute* find_attribute(const MeshDocument& doc, std::size_t part, const std::string& semantic) {
  const auto* state = dynamic_cast<const GltfState*>(doc.state.get());
  const std::vector<RawAttribute>* list = nullptr;
  if (state) list = &state->refs[part].attributes;
  if (const auto* d = dynamic_cast<const DracoState*>(doc.state.get())) list = &d->attributes;
  if (!list) return nullptr;
  for (const RawAttribute& a : *list)
    if (a.semantic == semantic) return &a;
  return nullptr;
}

// Every row of the format table: found by its name, extension and content type; its writer's
// output passes its own first-bytes check and reads back with the same counts; a format known
// by its magic number refuses every other format's output. A format added to core/io/formats/
// is tested here without a line changed.
TEST(FormatTable, EveryFormatReadsBackWhatItWritesAndKnowsItsFirstBytes) {
  const TriMesh mesh = test::add_noise(test::subdivided_octahedron(2), 0.2, 4);
  MeshDocument doc;
  doc.parts.push_back(mesh);
  const std::vector<PartOutput> outputs = {unscored_output(mesh.positions)};
  std::map<std::string, std::string> written;
  for (MeshFormat f : all_formats()) {
    const FormatSpec& spec = f.spec();
    EXPECT_EQ(format_from_name(spec.name), f);
    EXPECT_EQ(format_from_extension("scan." + std::string(spec.name)), f);
    EXPECT_EQ(format_from_content_type(std::string(spec.content_type) + "; charset=binary"), f);
    EXPECT_FALSE(spec.keeps.empty()) << spec.name;
    WriteOptions w;
    w.format = f;
    auto bytes = write_mesh(doc, outputs, w);
    ASSERT_TRUE(bytes.ok()) << spec.name << ": " << bytes.status().message();
    EXPECT_TRUE(spec.check_signature(bytes.value()).ok()) << spec.name;
    EXPECT_FALSE(spec.check_signature(std::string("\0\0\0\0\0\0", 6)).ok()) << spec.name;
    auto back = read_mesh(bytes.value(), f);
    ASSERT_TRUE(back.ok()) << spec.name << ": " << back.status().message();
    EXPECT_EQ(back.value().format, f);
    ASSERT_EQ(back.value().parts.size(), 1u) << spec.name;
    EXPECT_EQ(back.value().parts[0].face_count(), mesh.face_count()) << spec.name;
    written[std::string(spec.name)] = bytes.value();
  }
  for (MeshFormat f : all_formats()) {
    if (!f.spec().identified_by_magic) continue;
    for (const auto& [name, bytes] : written) {
      if (name == f.spec().name) continue;
      EXPECT_FALSE(f.spec().check_signature(bytes).ok()) << f.spec().name << " on " << name;
    }
  }
}

TEST(SimpleFormats, OffObjPlyRoundTripExactly) {
  const TriMesh mesh = test::add_noise(test::subdivided_octahedron(2), 0.3, 1);
  for (MeshFormat f : {MeshFormat::kOff, MeshFormat::kObj, MeshFormat::kPly}) {
    const std::string bytes = f == MeshFormat::kOff   ? write_off(mesh)
                              : f == MeshFormat::kObj ? write_obj(mesh)
                                                      : write_ply(mesh);
    auto back = read_mesh(bytes, f);
    ASSERT_TRUE(back.ok()) << format_name(f) << ": " << back.status().message();
    EXPECT_EQ(back.value().parts[0].positions, mesh.positions) << format_name(f);
    EXPECT_EQ(back.value().parts[0].triangles, mesh.triangles) << format_name(f);
  }
}

TEST(SimpleFormats, PolygonsAreFanTriangulatedAndExtraPropertiesIgnored) {
  const std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
      "property uchar red\nelement face 1\nproperty list uchar int vertex_indices\nproperty float quality\n"
      "end_header\n0 0 0 9\n1 0 0 9\n1 1 0 9\n0 1 0 9\n4 0 1 2 3 0.5\n";
  auto p = read_ply(ply);
  ASSERT_TRUE(p.ok()) << p.status().message();
  EXPECT_EQ(p.value().triangles, (std::vector<Triangle>{{0, 1, 2}, {0, 2, 3}}));
  auto o = read_obj("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/1 -1/1\n");
  ASSERT_TRUE(o.ok()) << o.status().message();
  EXPECT_EQ(o.value().triangles, (std::vector<Triangle>{{0, 1, 2}, {0, 2, 3}}));
  auto off = read_off("OFF\n# comment\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3 255 0 0\n");
  ASSERT_TRUE(off.ok()) << off.status().message();
  EXPECT_EQ(off.value().triangles.size(), 2u);
}

TEST(SimpleFormats, LyingCountsAreRefusedBeforeAllocating) {
  EXPECT_EQ(read_off("OFF\n1000000000 1 0\n0 0 0\n").status().code(), StatusCode::kLimitExceeded);
  EXPECT_EQ(read_off("OFF\n1000 1000 0\n0 0 0\n").status().code(), StatusCode::kInvalidInput);
  EXPECT_EQ(
      read_ply(
          "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\nend_header\n")
          .status()
          .code(),
      StatusCode::kInvalidInput);
  EXPECT_EQ(read_off("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n").status().code(),
            StatusCode::kInvalidInput);
  EXPECT_EQ(read_obj("v 0 0 0\nf 1 2 3\n").status().code(), StatusCode::kInvalidInput);
  EXPECT_EQ(read_mesh("nonsense", MeshFormat::kGlb).status().code(), StatusCode::kInvalidInput);
  EXPECT_EQ(read_mesh("nonsense", MeshFormat::kDrc).status().code(), StatusCode::kInvalidInput);
}

TEST(Gltf, GlbAndGltfRoundTripKeepVerticesTrianglesAndSaliency) {
  const TriMesh mesh = test::add_noise(test::subdivided_octahedron(3), 0.2, 2);
  const MeshDocument doc = document_of(mesh);
  const DocumentResult result = denoise(doc);
  for (MeshFormat f : {MeshFormat::kGlb, MeshFormat::kGltf}) {
    WriteOptions w;
    w.format = f;
    w.legend_method = f == MeshFormat::kGltf ? "ntf" : "";  // the legend names a method only if given one
    auto bytes = write_mesh(doc, result.outputs, w);
    ASSERT_TRUE(bytes.ok()) << bytes.status().message();
    EXPECT_EQ(bytes.value().find(R"("method":"ntf")") != std::string::npos, f == MeshFormat::kGltf);
    EXPECT_NE(bytes.value().find(R"("crease_angle_deg")"), std::string::npos);
    auto back = read_mesh(bytes.value(), f);
    ASSERT_TRUE(back.ok()) << back.status().message();
    ASSERT_EQ(back.value().parts.size(), 1u);
    EXPECT_EQ(back.value().parts[0].triangles, mesh.triangles);
    ASSERT_EQ(back.value().parts[0].vertex_count(), mesh.vertex_count());
    for (std::size_t i = 0; i < mesh.vertex_count(); ++i)  // float32 storage
      ASSERT_NEAR((back.value().parts[0].positions[i] - result.outputs[0].positions[i]).norm(), 0.0, 1e-6);
    const RawAttribute* cls = find_attribute(back.value(), 0, "_FEATURE_CLASS");
    const RawAttribute* sal = find_attribute(back.value(), 0, "_SALIENCY");
    ASSERT_TRUE(cls && sal && find_attribute(back.value(), 0, "_PRINCIPAL_DIR"));
    ASSERT_EQ(cls->count, mesh.vertex_count());
    for (std::size_t i = 0; i < cls->count; ++i)
      ASSERT_EQ(cls->bytes[i], static_cast<uint8_t>(result.outputs[0].saliency.classes[i]));
    const float* s = reinterpret_cast<const float*>(sal->bytes.data());
    EXPECT_FLOAT_EQ(s[3 * 7 + 1], static_cast<float>(result.outputs[0].saliency.saliency[7][1]));
  }
}

TEST(Draco, DrcAndDracoGlbRoundTripKeepCountsAndSaliency) {
  const TriMesh mesh = test::add_noise(test::subdivided_octahedron(3), 0.2, 3);
  const MeshDocument doc = document_of(mesh);
  const DocumentResult result = denoise(doc);
  std::vector<int> histogram(256, 0);
  for (FeatureClass c : result.outputs[0].saliency.classes) ++histogram[static_cast<uint8_t>(c)];
  for (MeshFormat f : {MeshFormat::kDrc, MeshFormat::kGlb}) {
    WriteOptions w;
    w.format = f;
    w.draco = true;
    w.draco_position_bits = 0;  // lossless, so values can be compared
    auto bytes = write_mesh(doc, result.outputs, w);
    ASSERT_TRUE(bytes.ok()) << bytes.status().message();
    auto back = read_mesh(bytes.value(), f);
    ASSERT_TRUE(back.ok()) << back.status().message();
    EXPECT_EQ(back.value().parts[0].vertex_count(), mesh.vertex_count()) << format_name(f);
    EXPECT_EQ(back.value().parts[0].face_count(), mesh.face_count()) << format_name(f);
    const RawAttribute* cls = find_attribute(back.value(), 0, "_FEATURE_CLASS");
    ASSERT_TRUE(cls && find_attribute(back.value(), 0, "_SALIENCY")) << format_name(f);
    std::vector<int> back_histogram(256, 0);  // Draco reorders vertices: compare the class counts
    for (uint8_t c : cls->bytes) ++back_histogram[c];
    EXPECT_EQ(back_histogram, histogram) << format_name(f);
  }
}

// A cube with its vertices split along the edges (one copy per face) and per-face UVs.
MeshDocument split_cube_glb() {
  const TriMesh welded = test::add_noise(test::grid_cube(4), 0.2, 11);
  TriMesh split;
  std::vector<float> uv;
  for (std::size_t f = 0; f < welded.face_count(); ++f) {
    Triangle t;
    for (int k = 0; k < 3; ++k) {
      split.positions.push_back(welded.positions[welded.triangles[f][k]]);
      uv.push_back(static_cast<float>(f % 7) / 7.0f);
      uv.push_back(static_cast<float>(k) / 3.0f);
      t[k] = static_cast<uint32_t>(split.positions.size() - 1);
    }
    split.triangles.push_back(t);
  }
  RawAttribute tex{"TEXCOORD_0", -1, TINYGLTF_COMPONENT_TYPE_FLOAT, 2, split.vertex_count(), {}};
  tex.bytes.resize(uv.size() * 4);
  std::memcpy(tex.bytes.data(), uv.data(), tex.bytes.size());
  const GltfState state = make_single_mesh_state({tex}, true);
  MeshDocument doc = document_of(split);
  const PartOutput identity = unscored_output(split.positions);
  WriteOptions w;
  auto bytes = write_gltf(state, doc.parts, {identity}, w);
  EXPECT_TRUE(bytes.ok());
  auto back = read_mesh(bytes.value(), MeshFormat::kGlb);
  EXPECT_TRUE(back.ok()) << back.status().message();
  return std::move(back).value();
}

TEST(Gltf, SplitVertexCubeComesBackWithoutCracksAndWithItsUvs) {
  const MeshDocument doc = split_cube_glb();
  const TriMesh& input = doc.parts[0];
  const RawAttribute* uv_in = find_attribute(doc, 0, "TEXCOORD_0");
  ASSERT_NE(uv_in, nullptr);
  const DocumentResult result = denoise(doc, 40);
  EXPECT_LT(result.summary.welded_vertices, input.vertex_count());
  auto bytes = write_mesh(doc, result.outputs, WriteOptions{});
  ASSERT_TRUE(bytes.ok());
  auto back = read_mesh(bytes.value(), MeshFormat::kGlb);
  ASSERT_TRUE(back.ok());
  const TriMesh& out = back.value().parts[0];
  ASSERT_EQ(out.vertex_count(), input.vertex_count());
  // Copies that shared a position before share it after (bit for bit: no cracks).
  std::size_t pairs = 0;
  for (std::size_t i = 0; i < input.vertex_count(); ++i)
    for (std::size_t j = i + 1; j < input.vertex_count(); ++j)
      if (input.positions[i] == input.positions[j]) {
        ++pairs;
        ASSERT_EQ(out.positions[i], out.positions[j]) << i << " " << j;
      }
  EXPECT_GT(pairs, 100u);
  const RawAttribute* uv_out = find_attribute(back.value(), 0, "TEXCOORD_0");
  ASSERT_NE(uv_out, nullptr);
  EXPECT_EQ(uv_out->bytes, uv_in->bytes);
  double moved = 0;
  for (std::size_t i = 0; i < out.vertex_count(); ++i)
    moved += (out.positions[i] - input.positions[i]).norm();
  EXPECT_GT(moved, 0.0);
}

TEST(Draco, DrcAndDracoGlbKeepUvsOfASplitCube) {
  const MeshDocument doc = split_cube_glb();
  const RawAttribute* uv_in = find_attribute(doc, 0, "TEXCOORD_0");
  ASSERT_NE(uv_in, nullptr);
  const DocumentResult result = denoise(doc, 10);
  auto sorted_pairs = [](const RawAttribute& a) {
    std::vector<std::pair<float, float>> uv(a.count);
    std::memcpy(uv.data(), a.bytes.data(), a.count * 8);
    std::sort(uv.begin(), uv.end());
    return uv;
  };
  for (MeshFormat f : {MeshFormat::kDrc, MeshFormat::kGlb}) {
    WriteOptions w;
    w.format = f;
    w.draco = true;
    auto bytes = write_mesh(doc, result.outputs, w);
    ASSERT_TRUE(bytes.ok()) << bytes.status().message();
    auto back = read_mesh(bytes.value(), f);
    ASSERT_TRUE(back.ok()) << back.status().message();
    const RawAttribute* uv_out = find_attribute(back.value(), 0, "TEXCOORD_0");
    ASSERT_NE(uv_out, nullptr) << format_name(f);
    EXPECT_EQ(uv_out->count, uv_in->count) << format_name(f);
    EXPECT_EQ(sorted_pairs(*uv_out), sorted_pairs(*uv_in)) << format_name(f);  // Draco reorders, values kept
  }
}

nlohmann::json glb_json(const std::string& glb) {
  auto text = json_text(glb, true);
  EXPECT_TRUE(text.ok()) << text.status().message();
  return nlohmann::json::parse(text.value());
}

// Denoises a .glb as read and writes it again; checks that what was written reads back as the
// same triangles and the positions just computed (so that the renumbered references hold).
std::string rewrite_glb(const std::string& glb, const TriMesh& mesh) {
  auto doc = read_mesh(glb, MeshFormat::kGlb);
  EXPECT_TRUE(doc.ok()) << doc.status().message();
  WriteOptions w;
  w.format = MeshFormat::kGlb;
  const DocumentResult result = denoise(doc.value());
  auto bytes = write_mesh(doc.value(), result.outputs, w);
  EXPECT_TRUE(bytes.ok()) << bytes.status().message();
  auto back = read_mesh(bytes.value(), MeshFormat::kGlb);
  EXPECT_TRUE(back.ok()) << back.status().message();
  if (!back.ok() || back.value().parts.size() != 1) return bytes.value();
  const TriMesh& read = back.value().parts[0];
  EXPECT_EQ(read.triangles, mesh.triangles);
  EXPECT_EQ(read.vertex_count(), mesh.vertex_count());
  for (std::size_t i = 0; i < read.vertex_count() && i < mesh.vertex_count(); ++i)  // float32 storage
    EXPECT_NEAR((read.positions[i] - result.outputs[0].positions[i]).norm(), 0.0, 1e-6) << "vertex " << i;
  const RawAttribute* cls = find_attribute(back.value(), 0, "_FEATURE_CLASS");
  EXPECT_TRUE(cls && cls->count == mesh.vertex_count() &&
              cls->bytes[7] == static_cast<uint8_t>(result.outputs[0].saliency.classes[7]));
  return bytes.value();
}

TEST(Gltf, RewritingAGlbDropsTheDataItReplacedUnlessAnUnknownExtensionMayReferToIt) {
  const TriMesh mesh = test::add_noise(test::subdivided_octahedron(4), 0.2, 3);  // 1026 vertices
  WriteOptions w;
  w.format = MeshFormat::kGlb;
  const MeshDocument doc = document_of(mesh);
  const std::string first = write_mesh(doc, denoise(doc).outputs, w).value();
  // A second run replaces POSITION and every saliency attribute: the first run's vertex block
  // (40 bytes a vertex) is no longer referred to and must not be carried along.
  const std::string second = rewrite_glb(first, mesh);
  EXPECT_LE(second.size(), first.size() + 256);
  const nlohmann::json j = glb_json(second);
  std::vector<bool> referenced(j["bufferViews"].size(), false);
  for (const auto& a : j["accessors"]) referenced.at(a["bufferView"].get<std::size_t>()) = true;
  EXPECT_TRUE(std::all_of(referenced.begin(), referenced.end(), [](bool r) { return r; }));
  std::size_t view_bytes = 0;
  for (const auto& v : j["bufferViews"]) view_bytes += v["byteLength"].get<std::size_t>() + 3;
  EXPECT_LE(j["buffers"][0]["byteLength"].get<std::size_t>(), view_bytes);

  // The same input with an extension we do not know (it might refer to a view by index):
  // nothing is dropped.
  nlohmann::json marked = glb_json(first);
  marked["extensionsUsed"] = {"EXT_made_up"};
  const std::string first_marked = replace_json(first, true, json_text(first, true).value(), marked);
  const std::string second_marked = rewrite_glb(first_marked, mesh);
  EXPECT_GE(second_marked.size(), first.size() + 40 * mesh.vertex_count());
  EXPECT_EQ(glb_json(second_marked)["bufferViews"].size(), glb_json(first)["bufferViews"].size() + 1);
}

TEST(Gltf, RequiredExtensionsWeCannotHonourAreRefusedByName) {
  const std::string gltf = R"({"asset":{"version":"2.0"},"extensionsUsed":["EXT_meshopt_compression"],
    "extensionsRequired":["EXT_meshopt_compression"],"meshes":[]})";
  auto r = read_mesh(gltf, MeshFormat::kGltf);
  EXPECT_EQ(r.status().code(), StatusCode::kUnsupported);
  EXPECT_NE(r.status().message().find("EXT_meshopt_compression"), std::string::npos) << r.status().message();
  std::string deep = R"({"asset":{"version":"2.0"},"extras":)";
  for (int i = 0; i < 1000; ++i) deep += "[";
  for (int i = 0; i < 1000; ++i) deep += "]";
  deep += "}";
  EXPECT_EQ(read_mesh(deep, MeshFormat::kGltf).status().code(), StatusCode::kLimitExceeded);
}

TEST(Readers, EveryTruncationOfSmallFilesIsRefusedOrReadWithoutCrash) {
  const TriMesh mesh = test::add_noise(test::subdivided_octahedron(1), 0.2, 4);
  const MeshDocument doc = document_of(mesh);
  const DocumentResult result = denoise(doc, 2);
  for (MeshFormat f : {MeshFormat::kGlb, MeshFormat::kGltf, MeshFormat::kDrc, MeshFormat::kOff,
                       MeshFormat::kPly, MeshFormat::kObj}) {
    WriteOptions w;
    w.format = f;
    auto bytes = write_mesh(doc, result.outputs, w);
    ASSERT_TRUE(bytes.ok());
    int refused = 0;
    for (std::size_t len = 0; len < bytes.value().size(); ++len) {
      const std::string prefix = bytes.value().substr(0, len);  // a copy: ASan sees over-reads
      auto r = read_mesh(prefix, f);
      if (!r.ok()) {
        ++refused;
        EXPECT_FALSE(r.status().message().empty());
      }
    }
    EXPECT_GT(refused, 0) << format_name(f);
  }
}

}  // namespace
}  // namespace md
