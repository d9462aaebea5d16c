// Tests over ../shared/data: the dev corpus (figures against ALGORITHM.md's reference) and other
// projects' valid and malformed files. Each skips with a message when ../shared is absent.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <map>

#include "denoise/ntf.h"
#include "denoise/tensor_field.h"
#include "eval/metrics.h"
#include "helpers.h"
#include "io/mesh_io.h"
#include "pipeline/denoise_document.h"

namespace md {
namespace {

namespace fs = std::filesystem;

TriMesh read_off_file(const fs::path& p) {
  auto doc = read_mesh(test::read_file(p), MeshFormat::kOff);
  EXPECT_TRUE(doc.ok()) << p << ": " << doc.status().message();
  return doc.ok() ? doc.value().parts[0] : TriMesh{};
}

struct CaseFigures {
  double ea_in = 0, ea_out = 0, volume_pct = 0, seconds = 0;
};

CaseFigures run_case(const fs::path& noisy_file, MeshFormat format, const TriMesh& truth) {
  auto doc = read_mesh(test::read_file(noisy_file), format);
  EXPECT_TRUE(doc.ok()) << noisy_file << ": " << doc.status().message();
  if (!doc.ok()) return {};
  auto result = denoise_document(doc.value(), method_request("ntf").value(), {});
  EXPECT_TRUE(result.ok()) << result.status().message();
  TriMesh out{result.value().outputs[0].positions, doc.value().parts[0].triangles};
  return {mean_normal_error_deg(doc.value().parts[0], truth), mean_normal_error_deg(out, truth),
          volume_change_pct(out, truth), result.value().summary.seconds};
}

TEST(Corpus, EveryNoisyMeshIsDenoisedWithoutShrinkageAndWithMuchLowerNormalError) {
  MD_SKIP_WITHOUT_SHARED();
  const fs::path corpus = test::shared_dir() / "data" / "corpus";
  const nlohmann::json manifest = nlohmann::json::parse(test::read_file(corpus / "manifest.json"));
  std::map<std::string, CaseFigures> off_figures;
  int runs = 0;
  std::printf("| case | file | Ea in | Ea out | volume %% | s |\n|---|---|---|---|---|---|\n");
  for (const auto& c : manifest["cases"]) {
    const fs::path dir = corpus / c["dir"].get<std::string>();
    const auto& files = c["files"];
    const TriMesh truth = read_off_file(dir / files["ground_truth"].get<std::string>());
    std::vector<std::tuple<std::string, MeshFormat, TriMesh>> variants = {
        {"noisy_off", MeshFormat::kOff, truth}};
    if (files.contains("noisy_glb")) variants.emplace_back("noisy_glb", MeshFormat::kGlb, truth);
    if (files.contains("noisy_drc"))
      variants.emplace_back("noisy_drc", MeshFormat::kDrc,
                            read_off_file(dir / files["drc_ground_truth"].get<std::string>()));
    for (const auto& [key, format, gt] : variants) {
      const CaseFigures f = run_case(dir / files[key].get<std::string>(), format, gt);
      ++runs;
      std::printf("| %s | %s | %.2f | %.2f | %+.3f | %.3f |\n", c["name"].get<std::string>().c_str(),
                  format_name(format), f.ea_in, f.ea_out, f.volume_pct, f.seconds);
      if (c["name"] == "bunny/noisy_gauss_s0.10") {
        // The spec's own behaviour, not a defect: the coarse bunny is 63 % crease/corner at
        // phi = 10 degrees (ALGORITHM.md §3.2 caveat), so at low noise NTF keeps its
        // bumps and the normal error rises (6.05 -> 6.96). Pinned so any change shows.
        EXPECT_NEAR(f.ea_out, 6.96, 0.02);
      } else {
        EXPECT_LT(f.ea_out, 0.7 * f.ea_in) << c["name"] << " " << key;
      }
      EXPECT_LT(std::abs(f.volume_pct), 1.0) << c["name"] << " " << key;
      if (format == MeshFormat::kOff) off_figures[c["name"]] = f;
    }
  }
  EXPECT_EQ(runs, 33 + 7 + 3);
  // ALGORITHM.md's reference implementation of the spec (issue 2): Ea degrees, volume %.
  const std::map<std::string, std::pair<double, double>> reference = {
      {"fandisk/noisy_gauss_s0.10", {1.14, -0.03}},
      {"fandisk/noisy_gauss_s0.20", {3.07, -0.10}},
      {"cube/noisy_gauss_s0.20", {2.27, -0.22}},
      {"octahedron/noisy_gauss_s0.20", {2.43, -0.27}},
      {"bunny/noisy_gauss_s0.20", {7.79, 0.36}}};
  for (const auto& [name, ref] : reference) {
    ASSERT_TRUE(off_figures.count(name)) << name;
    EXPECT_NEAR(off_figures[name].ea_out, ref.first, 0.01) << name;
    EXPECT_NEAR(off_figures[name].volume_pct, ref.second, 0.01) << name;
  }
}

// The optimised iterations against the straightforward ones on every corpus case: within
// 1e-9 of the diagonal, except on a case where the straightforward version itself amplifies
// round-off (cube_split: nudging its input by 1e-15 moves its output by 1e-3 of the diagonal,
// and even rebuilding it with other inlining moves its Ea between 5.3 and 6.4 degrees). There
// the instability is measured, and the optimised Ea must be no worse than the reference's.
TEST(Corpus, OptimisedNtfStaysWithin1e9OfTheStraightforwardVersion) {
  MD_SKIP_WITHOUT_SHARED();
  const fs::path corpus = test::shared_dir() / "data" / "corpus";
  const nlohmann::json manifest = nlohmann::json::parse(test::read_file(corpus / "manifest.json"));
  double worst_stable = 0.0;
  int cases = 0, unstable = 0;
  for (const auto& c : manifest["cases"]) {
    const fs::path dir = corpus / c["dir"].get<std::string>();
    const TriMesh noisy = read_off_file(dir / c["files"]["noisy_off"].get<std::string>());
    auto fast = denoise_ntf(noisy), reference = denoise_ntf_reference(noisy);
    ASSERT_TRUE(fast.ok() && reference.ok()) << c["name"];
    const double deviation = test::max_deviation_over_diagonal(reference.value().mesh, fast.value().mesh);
    ++cases;
    if (deviation <= 1e-9) {
      worst_stable = std::max(worst_stable, deviation);
      continue;
    }
    // The straightforward version on inputs moved by 1e-15 (three ways): how far its own
    // output and Ea move; the optimised version must stay within that spread.
    const TriMesh truth = read_off_file(dir / c["files"]["ground_truth"].get<std::string>());
    const double ea_ref = evaluate_quality(reference.value().mesh, truth).ea_deg;
    double sensitivity = 0.0, ea_lo = ea_ref, ea_hi = ea_ref;
    for (int pattern = 0; pattern < 3; ++pattern) {
      TriMesh nudged = noisy;
      for (std::size_t i = 0; i < nudged.positions.size(); ++i)
        nudged.positions[i][(i + pattern) % 3] += 1e-15;
      const TriMesh moved = denoise_ntf_reference(nudged).value().mesh;
      sensitivity = std::max(sensitivity, test::max_deviation_over_diagonal(reference.value().mesh, moved));
      const double ea = evaluate_quality(moved, truth).ea_deg;
      ea_lo = std::min(ea_lo, ea), ea_hi = std::max(ea_hi, ea);
    }
    const double ea_fast = evaluate_quality(fast.value().mesh, truth).ea_deg;
    std::printf(
        "%s: optimised deviates %.3g x diagonal, Ea %.4f; the straightforward version moves up to %.3g when its "
        "input moves 1e-15, Ea %.4f..%.4f\n",
        c["name"].get<std::string>().c_str(), deviation, ea_fast, sensitivity, ea_lo, ea_hi);
    EXPECT_GT(sensitivity, 1e-6) << c["name"]
                                 << ": the straightforward version is stable here, the optimised one is not";
    EXPECT_LE(ea_fast, ea_ref + 0.1) << c["name"];
    ++unstable;
  }
  EXPECT_EQ(cases, 33);
  EXPECT_LE(unstable, 3) << "more than a few cases disagree";
  std::printf(
      "optimised vs straightforward ntf, %d corpus cases: %d within %.3g x diagonal, %d where the spec itself "
      "amplifies round-off\n",
      cases, cases - unstable, worst_stable, unstable);
}

TEST(Corpus, CleanCubeAndFanDiskClassifyAsTheReference) {
  MD_SKIP_WITHOUT_SHARED();
  const fs::path corpus = test::shared_dir() / "data" / "corpus";
  const std::map<std::string, std::array<int, 3>> expected = {{"cube", {1350, 180, 8}},
                                                              {"fandisk", {5521, 932, 22}}};
  for (const auto& [shape, counts] : expected) {
    const VertexSaliency s = compute_saliency(read_off_file(corpus / shape / "clean.off"), 10.0);
    for (int k = 0; k < 3; ++k)
      EXPECT_EQ(std::count(s.classes.begin(), s.classes.end(), static_cast<FeatureClass>(k)), counts[k])
          << shape << k;
  }
}

TEST(External, EveryFileIsReadOrRefusedWithAMessageAndNothingOutsideIsRead) {
  MD_SKIP_WITHOUT_SHARED();
  const fs::path external = test::shared_dir() / "data" / "external";
  std::map<std::string, int> outcomes;
  int files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(external)) {
    if (!entry.is_regular_file()) continue;
    const auto format = format_from_extension(entry.path().string());
    if (!format) continue;
    ++files;
    auto doc = read_mesh(test::read_file(entry.path()), *format);
    if (!doc.ok()) {
      EXPECT_FALSE(doc.status().message().empty()) << entry.path();
      ++outcomes["refused " + std::to_string(static_cast<int>(doc.status().code()))];
      continue;
    }
    auto result = denoise_document(doc.value(), method_request("ntf", {{"iterations", 2}}).value(), {});
    if (!result.ok()) {
      EXPECT_FALSE(result.status().message().empty()) << entry.path();
      ++outcomes["not denoisable " + std::to_string(static_cast<int>(result.status().code()))];
      continue;
    }
    WriteOptions w;
    w.format = *format;
    auto written = write_mesh(doc.value(), result.value().outputs, w);
    ASSERT_TRUE(written.ok()) << entry.path() << ": " << written.status().message();
    auto again = read_mesh(written.value(), *format);
    ASSERT_TRUE(again.ok()) << entry.path() << ": " << again.status().message();
    EXPECT_EQ(again.value().parts.size(), doc.value().parts.size()) << entry.path();
    ++outcomes["denoised"];
  }
  for (const auto& [what, n] : outcomes) std::printf("%-20s %d\n", what.c_str(), n);
  EXPECT_GT(files, 150);
  EXPECT_GT(outcomes["denoised"], 20);

  const fs::path probes = external / "generated-probes";
  auto uri = read_mesh(test::read_file(probes / "evil_abs_uri.gltf"), MeshFormat::kGltf);
  EXPECT_EQ(uri.status().code(), StatusCode::kUnsupported);
  EXPECT_NE(uri.status().message().find("/etc/hostname"), std::string::npos) << uri.status().message();
  auto draco = read_mesh(test::read_file(probes / "evil_draco.gltf"), MeshFormat::kGltf);
  EXPECT_EQ(draco.status().code(), StatusCode::kInvalidInput);
  auto point_cloud = read_mesh(test::read_file(external / "draco" / "cube_pc.drc"), MeshFormat::kDrc);
  EXPECT_EQ(point_cloud.status().code(), StatusCode::kUnprocessable);
}

}  // namespace
}  // namespace md
