// Draco streams are checked for what they declare before Draco decodes them: the counts are
// read as Draco reads them (checked here against Draco itself on every .drc we have), and a
// small stream that claims a huge mesh is refused without the allocation.
#include <gtest/gtest.h>

#include <string>

#include "helpers.h"
#include "io/draco_header.h"
#include "io/mesh_io.h"
#include "pipeline/denoise_document.h"

namespace md {
namespace {

std::string drc_of(const TriMesh& mesh, int compression_level) {
  MeshDocument doc;
  doc.parts.push_back(mesh);
  auto result = denoise_document(doc, method_request("ntf").value(), {});
  WriteOptions w;
  w.format = MeshFormat::kDrc;
  w.draco_compression_level = compression_level;
  return write_mesh(doc, result.value().outputs, w).value();
}

void append_varint(std::string& s, uint32_t v) {
  do {
    const uint8_t low = v & 0x7f;
    v >>= 7;
    s += static_cast<char>(low | (v ? 0x80 : 0));
  } while (v);
}

void append_u32(std::string& s, uint32_t v) {
  for (int k = 0; k < 4; ++k) s += static_cast<char>((v >> (8 * k)) & 0xff);
}

TEST(DracoDeclared, CountsAreReadAsDracoReadsThem) {
  const TriMesh mesh = test::add_noise(test::subdivided_octahedron(3), 0.2, 2);
  // Level 0 is Draco's sequential coding, 7 its Edgebreaker; both carry metadata (attribute names).
  for (int level : {0, 7}) {
    auto declared = read_draco_declared(drc_of(mesh, level));
    ASSERT_TRUE(declared.ok()) << declared.status().message();
    EXPECT_EQ(declared.value().edgebreaker, level == 7);
    EXPECT_EQ(declared.value().faces, mesh.face_count()) << level;
    EXPECT_EQ(declared.value().vertices, mesh.vertex_count()) << level;
  }
  // Every Draco mesh stream of ../shared (Draco's own test files, versions 1.0 to 2.2): what
  // we read is what Draco decodes.
  MD_SKIP_WITHOUT_SHARED();
  int checked = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(test::shared_dir() / "data")) {
    if (entry.path().extension() != ".drc") continue;
    const std::string bytes = test::read_file(entry.path());
    auto doc = read_mesh(bytes, MeshFormat::kDrc);
    if (!doc.ok()) continue;  // point clouds, truncated probes
    auto declared = read_draco_declared(bytes);
    ASSERT_TRUE(declared.ok()) << entry.path() << ": " << declared.status().message();
    EXPECT_EQ(declared.value().faces, doc.value().parts[0].face_count()) << entry.path();
    ++checked;
  }
  EXPECT_GE(checked, 10);
}

TEST(DracoDeclared, ASmallStreamClaimingAHugeMeshIsRefusedBeforeDecoding) {
  // Bitstream 1.0, Edgebreaker, raw u32 counts: 858,993,459 faces in a 61-byte file (the shape
  // of google/draco#1169, which makes Draco itself take 20 GB).
  std::string old_edgebreaker =
      std::string("DRACO") + '\x01' + '\x00' + '\x01' + '\x01' + std::string(2, '\0') + '\x00';
  append_u32(old_edgebreaker, 0);
  append_u32(old_edgebreaker, 1000);
  append_u32(old_edgebreaker, 858993459);
  old_edgebreaker += std::string(32, '3');
  auto refused = read_mesh(old_edgebreaker, MeshFormat::kDrc);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), StatusCode::kLimitExceeded);
  EXPECT_NE(refused.status().message().find("858993459 triangles"), std::string::npos)
      << refused.status().message();

  // Bitstream 2.2, sequential, varint counts within the limits but far beyond what 20 bytes hold.
  std::string sequential = std::string("DRACO") + '\x02' + '\x02' + '\x01' + '\x00' + std::string(2, '\0');
  append_varint(sequential, 5'000'000);
  append_varint(sequential, 3'000'000);
  sequential += std::string(20, '\0');
  refused = read_mesh(sequential, MeshFormat::kDrc);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), StatusCode::kLimitExceeded);
  EXPECT_NE(refused.status().message().find("more than such a stream can hold"), std::string::npos);

  // The configured limits apply to what is declared, too.
  ReadLimits small;
  small.max_triangles = 100;
  refused = read_mesh(drc_of(test::subdivided_octahedron(3), 7), MeshFormat::kDrc, small);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("512 triangles; the limit is 100"), std::string::npos)
      << refused.status().message();
}

}  // namespace
}  // namespace md
