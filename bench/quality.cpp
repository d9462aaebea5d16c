// bench/quality: every method on every case of a corpus (a folder with manifest.json, default
// ../shared/data/corpus), the METRICS.md figures per case as Markdown, then a summary per
// method: means over the cases and the mean rank.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <sstream>

#include "bench_common.h"
#include "denoise/adaptive.h"
#include "denoise/tensor_field.h"
#include "eval/feature_accuracy.h"
#include "eval/metrics.h"
#include "io/file_bytes.h"
#include "io/mesh_io.h"
#include "pipeline/denoise_document.h"
#include "util/process_settings.h"

namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p) {
  std::string bytes;
  md::read_file_bytes(p.string(), bytes);  // a missing file reads as empty and fails to parse
  return bytes;
}

struct Row {
  md::QualityFigures q;
  double seconds = 0;
  // The output's classes against the same method's classes of the clean mesh, and against the
  // clean mesh's dihedral features above the case's crease threshold.
  md::FeatureAccuracy vs_clean, vs_dihedral;
  double sigma_rel = 0;  // the case's noise level
};

// A score as a percentage, "-" where it is undefined (no vertex given or having the class).
std::string pct(double v) {
  if (std::isnan(v)) return "-";
  char text[16];
  std::snprintf(text, sizeof text, "%.1f", 100 * v);
  return text;
}

void print_case(const std::string& name, const std::vector<std::pair<std::string, Row>>& rows,
                const md::QualityFigures& noisy) {
  std::printf(
      "\n### %s\n\n| method | Ea (deg) | Ev (1e-3) | Hd_sym (1e-3) | within 0.1%% | volume %% | crease (deg) | "
      "non-crease (deg) | flipped | s |\n|---|---|---|---|---|---|---|---|---|---|\n",
      name.c_str());
  auto line = [](const char* method, const md::QualityFigures& q, double s) {
    std::printf("| %s | %.2f | %.3f | %.2f | %.3f | %+.3f | %.2f | %.2f | %zu | %.3f |\n", method, q.ea_deg,
                q.ev * 1e3, q.hd_sym * 1e3, q.frac_gt_within, q.volume_change_pct, q.crease_mae_deg,
                q.noncrease_mae_deg, q.flipped_faces, s);
  };
  line("(noisy input)", noisy, 0.0);
  for (const auto& [method, row] : rows) line(method.c_str(), row.q, row.seconds);
  std::printf(
      "\nFeature classes of the output (%%), against the method's own classes of the clean mesh and against "
      "the clean mesh's dihedral features:\n\n| method | crease P | crease R | crease F1 | corner P | corner R | "
      "corner F1 | feature F1 | dihedral: crease F1 | corner F1 | feature F1 |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const auto& [method, row] : rows) {
    const md::FeatureAccuracy &a = row.vs_clean, &d = row.vs_dihedral;
    std::printf("| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |\n", method.c_str(),
                pct(a.crease.precision()).c_str(), pct(a.crease.recall()).c_str(), pct(a.crease.f1()).c_str(),
                pct(a.corner.precision()).c_str(), pct(a.corner.recall()).c_str(), pct(a.corner.f1()).c_str(),
                pct(a.feature.f1()).c_str(), pct(d.crease.f1()).c_str(), pct(d.corner.f1()).c_str(),
                pct(d.feature.f1()).c_str());
  }
}

// Per method: the mean feature F1 (crease or corner, against the method's classes of the clean
// mesh and against the dihedral features) over all cases and per noise level, over the cases
// where it is defined (a case without features, found or given, has none).
void print_feature_summary(const std::map<std::string, std::vector<std::pair<std::string, Row>>>& cases) {
  // method -> sigma -> sums and counts of the defined F1s, vs clean and vs dihedral
  std::map<std::string, std::map<double, std::array<double, 4>>> sums;
  for (const auto& [name, rows] : cases)
    for (const auto& [method, row] : rows)
      for (double level : {-1.0, row.sigma_rel}) {  // -1: all cases
        auto& s = sums[method][level];
        const double f = row.vs_clean.feature.f1(), g = row.vs_dihedral.feature.f1();
        if (!std::isnan(f)) {
          s[0] += f;
          s[1] += 1;
        }
        if (!std::isnan(g)) {
          s[2] += g;
          s[3] += 1;
        }
      }
  std::printf(
      "\n### Feature-class F1 (crease or corner, %%): all cases, then per noise level (sigma / mean edge)\n\n"
      "| method | all: vs clean | all: vs dihedral |");
  const auto& levels = sums.begin()->second;
  for (const auto& [level, s] : levels)
    if (level >= 0) std::printf(" %.2f: vs clean | %.2f: vs dihedral |", level, level);
  std::printf("\n|---|---|---|");
  for (const auto& [level, s] : levels)
    if (level >= 0) std::printf("---|---|");
  std::printf("\n");
  for (const auto& [method, by_level] : sums) {
    std::printf("| %s |", method.c_str());
    for (const auto& [level, s] : by_level)
      std::printf(" %s | %s |", pct(s[0] / s[1]).c_str(), pct(s[2] / s[3]).c_str());  // 0/0: "-"
    std::printf("\n");
  }
}

// Per method: means of Ea, Ev, crease error, |volume change| and the mean over cases of the
// method's rank (1 = best) on each of those four figures.
void print_summary(const std::map<std::string, std::vector<std::pair<std::string, Row>>>& cases) {
  std::map<std::string, std::array<double, 6>> sums;  // ea, ev, crease, |vol|, rank, seconds
  for (const auto& [name, rows] : cases) {
    const std::array<std::function<double(const Row&)>, 4> figure = {
        [](const Row& r) { return r.q.ea_deg; }, [](const Row& r) { return r.q.ev; },
        [](const Row& r) { return r.q.crease_mae_deg; },
        [](const Row& r) { return std::abs(r.q.volume_change_pct); }};
    for (const auto& [method, row] : rows) {
      auto& s = sums[method];
      for (int k = 0; k < 4; ++k) {
        s[k] += std::isfinite(figure[k](row)) ? figure[k](row) : 0.0;
        int rank = 1;
        for (const auto& other : rows) rank += figure[k](other.second) < figure[k](row);
        s[4] += rank / 4.0;
      }
      s[5] += row.seconds;
    }
  }
  const double n = static_cast<double>(cases.size());
  std::printf(
      "\n### Summary over %zu cases (means; rank averaged over Ea, Ev, crease and |volume|)\n\n"
      "| method | mean Ea (deg) | mean Ev (1e-3) | mean crease (deg) | mean abs volume %% | mean rank | total s |\n"
      "|---|---|---|---|---|---|---|\n",
      cases.size());
  for (const auto& [method, s] : sums)
    std::printf("| %s | %.2f | %.3f | %.2f | %.3f | %.2f | %.2f |\n", method.c_str(), s[0] / n,
                s[1] / n * 1e3, s[2] / n, s[3] / n, s[4] / n, s[5]);
}

// A method to compare: one of the table, or a variant of one (its own MethodSpec), with values.
struct Variant {
  std::shared_ptr<const md::MethodSpec> method;
  md::ParamValues values;
};

Variant table_method(const md::MethodSpec& m, md::ParamValues given = {}) {
  return {std::shared_ptr<const md::MethodSpec>(&m, [](const md::MethodSpec*) {}),
          md::resolve_params(m, given).value()};
}

// adaptive with one part off at a time (switches of AdaptiveOptions the table does not offer,
// at otherwise default options), and with other discrepancy factors (README's ablation).
void add_ablation_variants(std::vector<std::pair<std::string, Variant>>& variants) {
  const md::MethodSpec& adaptive = *md::find_method("adaptive");
  const std::pair<const char*, bool md::AdaptiveOptions::*> parts[] = {
      {"adaptive -stop", &md::AdaptiveOptions::use_discrepancy_stop},
      {"adaptive -shape-share", &md::AdaptiveOptions::use_shape_share},
      {"adaptive -white-share", &md::AdaptiveOptions::use_white_share},
      {"adaptive -curved-range", &md::AdaptiveOptions::use_curved_range},
      {"adaptive -smooth-shapes", &md::AdaptiveOptions::use_smooth_shapes},
      {"adaptive -widened-cutoff", &md::AdaptiveOptions::use_widened_cutoff},
      {"adaptive -curved-lowpass", &md::AdaptiveOptions::use_curved_lowpass},
      {"adaptive -crease-lines", &md::AdaptiveOptions::use_crease_lines},
      {"adaptive -divergence-stop", &md::AdaptiveOptions::use_divergence_stop},
      {"adaptive -drift-stop", &md::AdaptiveOptions::use_drift_stop},
      {"adaptive -second-difference", &md::AdaptiveOptions::use_second_difference_noise},
      {"adaptive -face-pairs", &md::AdaptiveOptions::use_face_pair_noise},
      {"adaptive -spikes", &md::AdaptiveOptions::use_spike_removal},
      {"adaptive -residual", &md::AdaptiveOptions::use_residual_restore},
      {"adaptive -absorbed-return", &md::AdaptiveOptions::use_absorbed_feature_restore},
      {"adaptive -lone-return", &md::AdaptiveOptions::use_lone_move_return},
      {"adaptive -cutoff", &md::AdaptiveOptions::use_range_cutoff},
      {"adaptive -plane-cut", &md::AdaptiveOptions::use_plane_cut},
      {"adaptive -fold-sides", &md::AdaptiveOptions::use_fold_sides},
      {"adaptive -boundary", &md::AdaptiveOptions::use_moving_boundary},
      {"adaptive -unfold", &md::AdaptiveOptions::use_fold_repair},
      {"adaptive -volume", &md::AdaptiveOptions::use_volume_correction}};
  for (const auto& [label, part] : parts) {
    auto without = std::make_shared<md::MethodSpec>(adaptive);
    without->run = [part = part](const md::TriMesh& mesh, const md::ParamValues&,
                                 const md::RunControl& control) {
      md::AdaptiveOptions o;
      o.*part = false;
      return md::denoise_adaptive(mesh, o, control);
    };
    variants.emplace_back(label, Variant{without, md::default_params(adaptive)});
  }
  for (double tau : {1.0, 1.15, 1.5, 2.0}) {
    char label[48];
    std::snprintf(label, sizeof label, "adaptive tau=%.2f", tau);
    variants.emplace_back(label, table_method(adaptive, {{"discrepancy", tau}}));
  }
}

}  // namespace

int main(int argc, char** argv) {
  md::reexec_with_process_settings(argv);
  std::string corpus = fs::path(MESHDENOISE_SOURCE_DIR).parent_path() / "shared" / "data" / "corpus";
  std::string methods_arg, filter;
  int threads = 0;
  bool ablation = false;
  CLI::App app{"bench/quality: quality figures of every method on a corpus"};
  app.add_option("--corpus", corpus, "folder with manifest.json")->capture_default_str();
  app.add_option("--methods", methods_arg, "comma-separated methods (default: all)");
  app.add_option("--cases", filter, "only cases whose name contains one of these comma-separated strings");
  app.add_option("--threads", threads, "threads (0 = all)");
  app.add_flag("--ablation", ablation,
               "also adaptive with each of its parts switched off and other discrepancy factors");
  CLI11_PARSE(app, argc, argv);
  const auto parsed = md::bench::parse_methods(methods_arg);
  if (!parsed) return 2;
  std::vector<const md::MethodSpec*> methods = *parsed;
  if (methods.empty()) methods = md::all_methods();
  std::vector<std::pair<std::string, Variant>> variants;
  for (const md::MethodSpec* method : methods) variants.emplace_back(method->name, table_method(*method));
  if (ablation) add_ablation_variants(variants);
  const fs::path dir(corpus);
  if (!fs::exists(dir / "manifest.json"))
    return std::fprintf(stderr, "no manifest.json in %s\n", corpus.c_str()), 2;
  const nlohmann::json manifest = nlohmann::json::parse(slurp(dir / "manifest.json"));
  std::printf("bench/quality: %s\ncorpus: %s\n", md::bench::machine_line(threads).c_str(), corpus.c_str());
  std::map<std::string, std::vector<std::pair<std::string, Row>>> cases;
  md::RunControl control;
  control.threads = threads;
  for (const auto& c : manifest["cases"]) {
    const std::string name = c["name"];
    bool wanted = filter.empty();
    std::stringstream wanted_list(filter);
    for (std::string part; std::getline(wanted_list, part, ',');)
      wanted = wanted || name.find(part) != std::string::npos;
    if (!wanted) continue;
    const fs::path case_dir = dir / c["dir"].get<std::string>();
    auto noisy =
        md::read_mesh(slurp(case_dir / c["files"]["noisy_off"].get<std::string>()), md::MeshFormat::kOff);
    auto truth =
        md::read_mesh(slurp(case_dir / c["files"]["ground_truth"].get<std::string>()), md::MeshFormat::kOff);
    if (!noisy.ok() || !truth.ok())
      return std::fprintf(stderr, "%s: cannot read the case\n", name.c_str()), 1;
    const md::TriMesh& gt = truth.value().parts[0];
    const std::vector<md::FeatureClass> dihedral_reference =
        md::dihedral_classes(gt, c.value("crease_deg", 30.0));
    std::vector<std::pair<std::string, Row>> rows;
    for (const auto& [label, variant] : variants) {
      auto result = md::denoise_document(noisy.value(), {variant.method.get(), variant.values}, control);
      if (!result.ok())
        return std::fprintf(stderr, "%s %s: %s\n", name.c_str(), label.c_str(),
                            result.status().message().c_str()),
               1;
      const md::TriMesh out{result.value().outputs[0].positions, gt.triangles};
      Row row{
          md::evaluate_quality(out, gt), result.value().summary.seconds, {}, {}, c.value("sigma_rel", 0.0)};
      const std::vector<md::FeatureClass>& classes = result.value().outputs[0].saliency.classes;
      const double crease_angle =
          variant.values.count("crease_angle") ? variant.values.at("crease_angle") : 10.0;
      row.vs_clean = md::feature_accuracy(classes, md::compute_saliency(gt, crease_angle, threads).classes);
      row.vs_dihedral = md::feature_accuracy(classes, dihedral_reference);
      rows.push_back({label, row});
    }
    print_case(name, rows, md::evaluate_quality(noisy.value().parts[0], gt));
    std::fflush(stdout);
    cases[name] = std::move(rows);
  }
  print_summary(cases);
  print_feature_summary(cases);
  return 0;
}
