// bench/robustness: meshes and noise the dev corpus does not have, generated here: Gaussian
// noise along the normals, impulse noise (spikes), 4:1 anisotropic triangles, strongly
// non-uniform triangle sizes and an open mesh, each denoised by the methods asked for (default
// adaptive, ntf, bilateral-normal) and scored against the clean mesh (Ea, Ev, volume).
// Prints Markdown; a '!' marks a result worse than its noisy input on Ea or Ev.
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>

#include "bench_common.h"
#include "denoise/methods.h"
#include "eval/metrics.h"
#include "mesh/shapes.h"
#include "util/process_settings.h"

namespace {

using md::TriMesh;
using md::Vec3;

std::vector<std::pair<std::string, TriMesh>> clean_shapes() {
  namespace s = md::shapes;
  std::vector<std::pair<std::string, TriMesh>> out = {{"cube 16x16", s::grid_cube(16)},
                                                      {"octahedron", s::subdivided_octahedron(4)},
                                                      {"torus", s::torus(1.0, 0.4, 64, 32)}};
  TriMesh box = s::grid_cube(16);  // 4:1 triangles: the box stretched along x
  for (Vec3& p : box.positions) p[0] *= 4.0;
  out.emplace_back("box, 4:1 triangles", box);
  TriMesh graded = s::grid_cube(16);  // x -> sign(x) x^2 keeps every face planar, sizes vary 30:1
  for (Vec3& p : graded.positions) p[0] = std::copysign(p[0] * p[0], p[0]);
  out.emplace_back("cube, graded sizes", graded);
  TriMesh open = s::grid_cube(16);  // the top face removed: a boundary loop
  std::vector<md::Triangle> kept;
  for (const md::Triangle& t : open.triangles)
    if (open.positions[t[0]][2] + open.positions[t[1]][2] + open.positions[t[2]][2] < 2.999)
      kept.push_back(t);
  std::vector<uint32_t> index(open.vertex_count(), UINT32_MAX);
  TriMesh compact;  // without the top's now unused vertices (they would count in Ev)
  for (md::Triangle& t : kept)
    for (uint32_t& v : t) {
      if (index[v] == UINT32_MAX) {
        index[v] = static_cast<uint32_t>(compact.positions.size());
        compact.positions.push_back(open.positions[v]);
      }
      v = index[v];
    }
  compact.triangles = kept;
  out.emplace_back("open box", compact);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  md::reexec_with_process_settings(argv);
  std::string methods_arg = "adaptive,ntf,bilateral-normal";
  int threads = 0;
  CLI::App app{"bench/robustness: denoisers on generated meshes and noise outside the dev corpus"};
  app.add_option("--methods", methods_arg, "comma-separated methods")->capture_default_str();
  app.add_option("--threads", threads, "threads (0 = all)");
  CLI11_PARSE(app, argc, argv);
  const auto parsed = md::bench::parse_methods(methods_arg);
  if (!parsed) return 2;
  const std::vector<const md::MethodSpec*> methods = *parsed;
  std::printf(
      "bench/robustness: %s\n\nEach cell: Ea (deg) / Ev (1e-3) / volume %%; '!' = worse than the noisy input on Ea or Ev.\n\n"
      "| mesh | noise | noisy input |",
      md::bench::machine_line(threads).c_str());
  for (const md::MethodSpec* m : methods) std::printf(" %s |", m->name.c_str());
  std::printf("\n|---|---|---|");
  for (std::size_t k = 0; k < methods.size(); ++k) std::printf("---|");
  std::printf("\n");
  md::RunControl control;
  control.threads = threads;
  for (const auto& [name, clean] : clean_shapes()) {
    const std::pair<const char*, TriMesh> noisy_versions[] = {
        {"Gaussian 0.3, random direction", md::shapes::add_noise(clean, 0.3, 7)},
        {"Gaussian 0.3 along the normal", md::shapes::add_normal_noise(clean, 0.3, 8)},
        {"impulse: 10 % of vertices, 1 edge", md::shapes::add_spikes(clean, 0.1, 1.0, 9)}};
    for (const auto& [noise, noisy] : noisy_versions) {
      const md::QualityFigures before = md::evaluate_quality(noisy, clean);
      std::printf("| %s | %s | %.2f / %.3f |", name.c_str(), noise, before.ea_deg, before.ev * 1e3);
      for (const md::MethodSpec* m : methods) {
        auto r = md::denoise(noisy, *m, md::default_params(*m), control);
        if (!r.ok())
          return std::fprintf(stderr, "%s: %s\n", m->name.c_str(), r.status().message().c_str()), 1;
        const md::QualityFigures q = md::evaluate_quality(r.value().mesh, clean);
        const bool worse = q.ea_deg > before.ea_deg || q.ev > before.ev;
        char volume[32] = "open";  // no enclosed volume
        if (std::isfinite(q.volume_change_pct))
          std::snprintf(volume, sizeof volume, "%+.2f", q.volume_change_pct);
        std::printf(" %.2f / %.3f / %s%s |", q.ea_deg, q.ev * 1e3, volume, worse ? " !" : "");
      }
      std::printf("\n");
      std::fflush(stdout);
    }
  }
  return 0;
}
