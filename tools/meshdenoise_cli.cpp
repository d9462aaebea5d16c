// meshdenoise IN OUT: denoise one mesh file with the normal-tensor method.
#include <CLI/CLI.hpp>
#include <unistd.h>

#include <cstdio>

#include "io/file_bytes.h"
#include "io/mesh_io.h"
#include "pipeline/denoise_document.h"
#include "util/huge_pages.h"

namespace {

struct CliArgs {
  std::string input, output, saliency_csv;
  std::string method = "ntf";
  md::MethodOptions options;
  double crease_angle = 10.0;
  int iterations = -1;  // -1: the method's own default
  int threads = 0;
  bool draco = false;
  int draco_bits = 14;
  bool quiet = false;
};

int fail(const std::string& message) {
  std::fprintf(stderr, "meshdenoise: %s\n", message.c_str());
  return 1;
}

void draw_progress(const md::Progress& p) {
  const int width = 40;
  const int filled = p.total > 0 ? width * p.iteration / p.total : width;
  std::fprintf(stderr, "\r%-8s [%.*s%*s] %d/%d", p.stage, filled, "########################################",
               width - filled, "", p.iteration, p.total);
  std::fflush(stderr);
}

int run(const CliArgs& args) {
  const auto in_format = md::format_from_extension(args.input);
  const auto out_format = md::format_from_extension(args.output);
  if (!in_format) return fail("cannot tell the format of '" + args.input + "' (use .glb .gltf .drc .off .ply .obj)");
  if (!out_format) return fail("cannot tell the format of '" + args.output + "' (use .glb .gltf .drc .off .ply .obj)");
  std::string bytes;
  if (!md::read_file_bytes(args.input, bytes)) return fail("cannot read '" + args.input + "'");
  auto doc = md::read_mesh(bytes, *in_format);
  if (!doc.ok()) return fail(args.input + ": " + doc.status().message());
  std::string().swap(bytes);  // the document holds what the writer needs; a scan's file is 100+ MB

  md::RunControl control;
  control.threads = args.threads;
  const bool show_progress = !args.quiet && isatty(STDERR_FILENO);
  if (show_progress) control.on_progress = draw_progress;
  md::MethodOptions options = args.options;
  options.method = *md::method_from_name(args.method);
  md::set_crease_angle(options, args.crease_angle);
  if (args.iterations >= 0) md::set_main_iterations(options, args.iterations);
  auto result = md::denoise_document(doc.value(), options, control);
  if (show_progress) std::fprintf(stderr, "\n");
  if (!result.ok()) return fail(args.input + ": " + result.status().message());

  md::WriteOptions write;
  write.format = *out_format;
  write.draco = args.draco;
  write.draco_position_bits = args.draco_bits;
  write.legend_method = args.method;
  write.legend_crease_angle_deg = args.crease_angle;
  auto out = md::write_mesh(doc.value(), result.value().outputs, write);
  if (!out.ok()) return fail(args.output + ": " + out.status().message());
  if (!md::write_file_bytes(args.output, out.value())) return fail("cannot write '" + args.output + "'");
  if (!args.saliency_csv.empty() && !md::write_file_bytes(args.saliency_csv, md::saliency_csv(result.value().outputs)))
    return fail("cannot write '" + args.saliency_csv + "'");

  const md::DocumentSummary& s = result.value().summary;
  if (!args.quiet)
    std::printf("%s: %zu vertices (%zu welded), %zu faces, %zu crease, %zu corner, %d iterations, %.3f s, "
                "mean displacement %.6g\n",
                args.output.c_str(), s.vertices, s.welded_vertices, s.faces, s.crease, s.corner, s.iterations,
                s.seconds.total, s.mean_displacement);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  md::reexec_with_huge_pages(argv);
  CliArgs args;
  CLI::App app{"meshdenoise: feature-preserving mesh denoising (normal tensor framework, Tsuchie & Higashi 2012)"};
  app.add_option("input", args.input, "input mesh (.glb .gltf .drc .off .ply .obj)")->required();
  app.add_option("output", args.output, "output mesh; the format follows the extension")->required();
  md::MethodOptions& m = args.options;
  std::vector<std::string> names;
  for (md::Method method : md::all_methods()) names.push_back(md::method_name(method));
  app.add_option("--method", args.method, "denoising method")->check(CLI::IsMember(names))->capture_default_str();
  app.add_option("--crease-angle", args.crease_angle, "crease angle phi in degrees (Eq. 11; also amcf and saliency)")
      ->check(CLI::Range(0.001, 179.999))->capture_default_str();
  app.add_option("--iterations", args.iterations,
                 "main iterations: ntf N (40), laplacian/amcf steps (40), taubin pairs (20), fnf vertex steps (20), "
                 "bilateral/guided normal iterations (20), adaptive rounds at most (60)")->check(CLI::Range(0, 10000));
  app.add_option("--tensor-iterations", m.ntf.tensor_iterations, "ntf: tensor smoothing passes T")
      ->check(CLI::Range(0, 100))->capture_default_str();
  app.add_option("--lambda", m.laplacian.lambda, "laplacian: step")->capture_default_str();
  app.add_option("--taubin-lambda", m.taubin.lambda, "taubin: shrinking step")->capture_default_str();
  app.add_option("--taubin-mu", m.taubin.mu, "taubin: inflating step")->capture_default_str();
  app.add_option("--amcf-step", m.amcf.step, "amcf: step k in units of mean edge length squared")->capture_default_str();
  app.add_option("--fnf-step", m.fnf.step, "fnf: step k of Eq. 6")->capture_default_str();
  app.add_option("--sigma-s", m.bilateral.sigma_s, "bilateral-normal/guided-normal/fnf: range sigma")
      ->each([&m](const std::string& v) { m.guided.sigma_s = m.fnf.sigma_s = m.adaptive.sigma_s = std::stod(v); })
      ->capture_default_str();
  app.add_option("--discrepancy", m.adaptive.discrepancy, "adaptive: stop at this x the estimated noise of RMS movement")
      ->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--vertex-iterations", m.bilateral.vertex_iterations, "bilateral-normal/guided-normal: vertex updates")
      ->each([&m](const std::string& v) { m.guided.vertex_iterations = std::stoi(v); })->capture_default_str();
  app.add_option("--radius", m.guided.radius_multiple, "guided-normal: neighbourhood radius in mean face distances")
      ->capture_default_str();
  app.add_option("--threads", args.threads, "worker threads (0 = all cores)")->check(CLI::Range(0, 1024))->capture_default_str();
  app.add_option("--saliency-csv", args.saliency_csv, "write per-vertex saliency, class and direction as CSV");
  app.add_flag("--draco", args.draco, "compress glTF output with KHR_draco_mesh_compression");
  app.add_option("--draco-position-bits", args.draco_bits, "Draco position quantisation bits (0 = lossless)")
      ->check(CLI::Range(0, 30))->capture_default_str();
  app.add_flag("-q,--quiet", args.quiet, "no progress bar and no summary line");
  CLI11_PARSE(app, argc, argv);
  return run(args);
}
