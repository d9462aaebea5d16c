// bench/robustness: the families of meshes and noise where feature-preserving filters fail
// (bench/robustness_cases.h: coarse organic meshes, an open sheet with a fold, isotropic noise on
// sharp shapes, anisotropic triangles, corners, and the first round's other noise and sampling),
// each case denoised by every method (or those asked for) and scored against its clean mesh.
// Prints Markdown: per family, each method's Ea with the figures it made worse than the noisy
// input; the candidate method's every figure; and the summary by family against the quality
// issue's rule: no case worse than its input on Ea, Ev, crease error or symmetric Hausdorff
// distance, and first or within 5 % of the first method on mean Ea in every family; with --seeds,
// how often the candidate ends worse than the input over other draws of each case's noise.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>

#include "bench_common.h"
#include "denoise/methods.h"
#include "eval/metrics.h"
#include "robustness_cases.h"
#include "util/process_settings.h"

namespace {

using md::QualityFigures;

// The figures the never-worse rule reads, each with its name, higher being worse.
struct RuleFigure {
  const char* name;
  double QualityFigures::*field;
};
constexpr RuleFigure kRuleFigures[] = {{"Ea", &QualityFigures::ea_deg},
                                       {"Ev", &QualityFigures::ev},
                                       {"crease", &QualityFigures::crease_mae_deg},
                                       {"Hd", &QualityFigures::hd_sym}};

// The rule's figures of `q` that are worse than the noisy input's, comma-separated ("" if none).
std::string worse_than_input(const QualityFigures& q, const QualityFigures& noisy) {
  std::string names;
  for (const RuleFigure& f : kRuleFigures)
    if (q.*f.field > noisy.*f.field) names += (names.empty() ? "" : ",") + std::string(f.name);
  return names;
}

struct CaseResult {
  const md::bench::RobustnessCase* c;
  QualityFigures noisy;
  std::vector<QualityFigures> by_method;  // in the order of the methods
};

void print_family_table(const std::string& family, const std::vector<CaseResult>& results,
                        const std::vector<const md::MethodSpec*>& methods) {
  std::printf("\n### %s\n\nEa (deg) of each output; after '!', the figures it made worse than the input.\n\n",
              family.c_str());
  std::printf("| mesh | noise | input Ea |");
  for (const md::MethodSpec* m : methods) std::printf(" %s |", m->name.c_str());
  std::printf("\n|---|---|---|");
  for (std::size_t k = 0; k < methods.size(); ++k) std::printf("---|");
  std::printf("\n");
  for (const CaseResult& r : results) {
    if (r.c->family != family) continue;
    std::printf("| %s | %s | %.2f |", r.c->mesh.c_str(), r.c->noise.c_str(), r.noisy.ea_deg);
    for (const QualityFigures& q : r.by_method) {
      const std::string worse = worse_than_input(q, r.noisy);
      std::printf(" %.2f%s |", q.ea_deg, worse.empty() ? "" : (" !" + worse).c_str());
    }
    std::printf("\n");
  }
}

// Every figure of the candidate method beside the noisy input's, case by case.
void print_candidate_table(const std::vector<CaseResult>& results, std::size_t candidate, const char* name) {
  std::printf(
      "\n### %s, every figure (input -> output; '!' where the output is worse)\n\n"
      "| family | mesh | noise | Ea (deg) | Ev (1e-3) | crease (deg) | Hd_sym (1e-3) | volume %% |\n"
      "|---|---|---|---|---|---|---|---|\n",
      name);
  for (const CaseResult& r : results) {
    const QualityFigures &in = r.noisy, &out = r.by_method[candidate];
    auto cell = [](double before, double after, double scale) {
      char text[48];
      std::snprintf(text, sizeof text, "%.2f -> %.2f%s", before * scale, after * scale,
                    after > before ? " !" : "");
      return std::string(text);
    };
    char volume[32] = "open";
    if (std::isfinite(out.volume_change_pct))
      std::snprintf(volume, sizeof volume, "%+.2f", out.volume_change_pct);
    std::printf("| %s | %s | %s | %s | %s | %s | %s | %s |\n", r.c->family.c_str(), r.c->mesh.c_str(),
                r.c->noise.c_str(), cell(in.ea_deg, out.ea_deg, 1).c_str(), cell(in.ev, out.ev, 1e3).c_str(),
                cell(in.crease_mae_deg, out.crease_mae_deg, 1).c_str(),
                cell(in.hd_sym, out.hd_sym, 1e3).c_str(), volume);
  }
}

// Mean Ea per family and method, the first method, and the candidate against the rule. Returns
// whether the candidate meets it in every family.
bool print_summary(const std::vector<std::string>& families, const std::vector<CaseResult>& results,
                   const std::vector<const md::MethodSpec*>& methods, std::size_t candidate) {
  std::printf("\n### By family: mean Ea (deg); the rule for %s\n\n| family | cases |",
              methods[candidate]->name.c_str());
  for (const md::MethodSpec* m : methods) std::printf(" %s |", m->name.c_str());
  std::printf(" first | %s / first | %s worse than input |\n|---|---|", methods[candidate]->name.c_str(),
              methods[candidate]->name.c_str());
  for (std::size_t k = 0; k < methods.size() + 3; ++k) std::printf("---|");
  std::printf("\n");
  bool all_met = true;
  for (const std::string& family : families) {
    std::vector<double> mean(methods.size(), 0.0);
    int cases = 0, worse = 0;
    for (const CaseResult& r : results) {
      if (r.c->family != family) continue;
      ++cases;
      for (std::size_t k = 0; k < methods.size(); ++k) mean[k] += r.by_method[k].ea_deg;
      worse += !worse_than_input(r.by_method[candidate], r.noisy).empty();
    }
    for (double& m : mean) m /= std::max(cases, 1);
    const std::size_t first = std::min_element(mean.begin(), mean.end()) - mean.begin();
    const double ratio = mean[candidate] / mean[first];
    all_met = all_met && ratio <= 1.05 && worse == 0;
    std::printf("| %s | %d |", family.c_str(), cases);
    for (double m : mean) std::printf(" %.2f |", m);
    std::printf(" %s | %.3f%s | %d of %d%s |\n", methods[first]->name.c_str(), ratio,
                ratio <= 1.05 ? "" : " (**> 1.05**)", worse, cases, worse ? " (**not met**)" : "");
  }
  return all_met;
}

// How often the candidate makes each case worse than its input, over `seeds` draws of its noise
// (the bench's own and seeds - 1 others): one seed can pass or fail a case by luck.
struct SeedCounts {
  int worse = 0;                 // draws with any rule figure worse than the input
  int by_figure[4] = {};         // per kRuleFigures entry
  double ea_in = 0, ea_out = 0;  // sums over the draws
};

void add_draw(const QualityFigures& in, const QualityFigures& out, SeedCounts& counts) {
  counts.worse += !worse_than_input(out, in).empty();
  for (std::size_t f = 0; f < std::size(kRuleFigures); ++f)
    counts.by_figure[f] += out.*kRuleFigures[f].field > in.*kRuleFigures[f].field;
  counts.ea_in += in.ea_deg;
  counts.ea_out += out.ea_deg;
}

// The counts over `seeds` draws: the first is the main pass's (`results`), the others are drawn
// and denoised here. Empty, with the message on stderr, if the method fails on one.
std::vector<SeedCounts> count_over_seeds(const std::filesystem::path& shared_data,
                                         const std::vector<CaseResult>& results, std::size_t candidate,
                                         const md::MethodSpec& method, int seeds,
                                         const md::RunControl& control) {
  std::vector<SeedCounts> counts(results.size());
  for (std::size_t k = 0; k < results.size(); ++k)
    add_draw(results[k].noisy, results[k].by_method[candidate], counts[k]);
  for (int draw = 1; draw < seeds; ++draw) {
    std::vector<std::string> skipped;
    const auto cases =
        md::bench::robustness_cases(shared_data, skipped, 7 + 1000 * static_cast<uint32_t>(draw));
    for (std::size_t k = 0; k < cases.size() && k < counts.size(); ++k) {
      auto out = md::denoise(cases[k].noisy, method, md::default_params(method), control);
      if (!out.ok()) {
        std::fprintf(stderr, "%s on %s, draw %d: %s\n", method.name.c_str(), cases[k].mesh.c_str(), draw,
                     out.status().message().c_str());
        return {};
      }
      add_draw(md::evaluate_quality(cases[k].noisy, cases[k].clean),
               md::evaluate_quality(out.value().mesh, cases[k].clean), counts[k]);
    }
  }
  return counts;
}

void print_seed_table(const std::vector<CaseResult>& results, const std::vector<SeedCounts>& counts,
                      const char* name, int seeds) {
  std::printf(
      "\n### %s over %d draws of the noise (seeds 7 + 1000 k + case)\n\n"
      "| family | mesh | noise | mean Ea in -> out | worse than input | Ea | Ev | crease | Hd |\n"
      "|---|---|---|---|---|---|---|---|---|\n",
      name, seeds);
  int cases_worse = 0, draws_worse = 0;
  for (std::size_t k = 0; k < results.size() && k < counts.size(); ++k) {
    const SeedCounts& c = counts[k];
    std::printf("| %s | %s | %s | %.2f -> %.2f | %d of %d |", results[k].c->family.c_str(),
                results[k].c->mesh.c_str(), results[k].c->noise.c_str(), c.ea_in / seeds, c.ea_out / seeds,
                c.worse, seeds);
    for (int n : c.by_figure) std::printf(" %d |", n);
    std::printf("\n");
    cases_worse += c.worse > 0;
    draws_worse += c.worse;
  }
  std::printf("\n%d of %zu cases worse than their input on some draw; %d of %zu outputs in all\n",
              cases_worse, counts.size(), draws_worse, counts.size() * static_cast<std::size_t>(seeds));
}

}  // namespace

int main(int argc, char** argv) {
  md::reexec_with_process_settings(argv);
  std::string methods_arg, candidate_name = "adaptive";
  int threads = 0, seeds = 1;
  CLI::App app{
      "bench/robustness: denoisers on generated families of meshes and noise outside the dev corpus"};
  app.add_option("--methods", methods_arg, "comma-separated methods (default: all)");
  app.add_option("--candidate", candidate_name, "the method the rule is checked for")->capture_default_str();
  app.add_option("--threads", threads, "threads (0 = all)");
  app.add_option(
         "--seeds", seeds,
         "also count, over this many draws of each case's noise, how often the candidate ends worse than its input")
      ->check(CLI::Range(1, 1000));
  CLI11_PARSE(app, argc, argv);
  std::vector<const md::MethodSpec*> methods = md::all_methods();
  if (!methods_arg.empty()) {
    const auto parsed = md::bench::parse_methods(methods_arg);
    if (!parsed) return 2;
    methods = *parsed;
  }
  const auto candidate_at = std::find(methods.begin(), methods.end(), md::find_method(candidate_name));
  if (candidate_at == methods.end())
    return std::fprintf(stderr, "--candidate %s is not among the methods\n", candidate_name.c_str()), 2;
  const std::size_t candidate = candidate_at - methods.begin();

  std::vector<std::string> skipped;
  const std::filesystem::path shared_data =
      std::filesystem::path(MESHDENOISE_SOURCE_DIR).parent_path() / "shared" / "data";
  const auto cases = md::bench::robustness_cases(shared_data, skipped);
  std::printf("bench/robustness: %s; %zu cases\n", md::bench::machine_line(threads).c_str(), cases.size());
  for (const std::string& s : skipped) std::printf("skipped: %s\n", s.c_str());
  md::RunControl control;
  control.threads = threads;
  std::vector<CaseResult> results;
  std::vector<std::string> families;
  for (const auto& c : cases) {
    if (std::find(families.begin(), families.end(), c.family) == families.end()) families.push_back(c.family);
    CaseResult r{&c, md::evaluate_quality(c.noisy, c.clean), {}};
    for (const md::MethodSpec* m : methods) {
      auto out = md::denoise(c.noisy, *m, md::default_params(*m), control);
      if (!out.ok())
        return std::fprintf(stderr, "%s on %s: %s\n", m->name.c_str(), c.mesh.c_str(),
                            out.status().message().c_str()),
               1;
      r.by_method.push_back(md::evaluate_quality(out.value().mesh, c.clean));
    }
    results.push_back(std::move(r));
  }
  for (const std::string& family : families) print_family_table(family, results, methods);
  print_candidate_table(results, candidate, methods[candidate]->name.c_str());
  const bool met = print_summary(families, results, methods, candidate);
  std::printf("\nThe rule for %s: %s\n", methods[candidate]->name.c_str(),
              met ? "met in every family" : "**not met**");
  if (seeds > 1) {
    const auto counts =
        count_over_seeds(shared_data, results, candidate, *methods[candidate], seeds, control);
    if (counts.empty()) return 1;
    print_seed_table(results, counts, methods[candidate]->name.c_str(), seeds);
  }
  return 0;
}
