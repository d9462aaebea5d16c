// meshdenoise IN OUT: denoise one mesh file with any method of the table (the normal-tensor one by default).
#include <unistd.h>
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <map>

#include "denoise/method_registry.h"
#include "io/file_bytes.h"
#include "io/mesh_io.h"
#include "pipeline/process.h"
#include "util/process_settings.h"

namespace {

struct CliArgs {
  std::string input, output, saliency_csv;
  std::string method;
  std::map<std::string, std::string, std::less<>> param_texts;  // every parameter name -> what was typed
  std::map<std::string, CLI::Option*> param_options;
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

// ".drc .glb .gltf ..." from the format table.
std::string extensions() { return "." + md::format_names(false, " ."); }

std::string flag_of(std::string name) {
  std::replace(name.begin(), name.end(), '_', '-');
  return "--" + name;
}

// "ntf: N: outer iterations (40 iterations, [0, 1000]); laplacian, amcf: ..." for one parameter
// name, methods that describe it alike named together.
std::string param_help(const std::string& name) {
  std::vector<std::pair<std::string, std::string>> groups;  // what it is -> the methods it is that in
  for (const md::MethodSpec* m : md::all_methods()) {
    const md::ParamSpec* p = md::find_param(*m, name);
    if (!p) continue;
    const std::string text = p->description + " (" + md::number_text(p->default_value) +
                             (p->unit.empty() ? "" : " " + p->unit) + ", " + md::range_text(*p) + ")";
    auto same = std::find_if(groups.begin(), groups.end(), [&](const auto& g) { return g.first == text; });
    if (same == groups.end())
      groups.push_back({text, m->name});
    else
      same->second += ", " + m->name;
  }
  std::string help;
  for (const auto& [text, methods] : groups) help += (help.empty() ? "" : "; ") + methods + ": " + text;
  return help;
}

// One option per parameter name of any method; which method it applies to is checked after parsing.
void add_param_options(CLI::App& app, CliArgs& args) {
  for (const md::MethodSpec* m : md::all_methods())
    for (const md::ParamSpec& p : m->params) {
      if (args.param_options.count(p.name)) continue;
      args.param_options[p.name] =
          app.add_option(flag_of(p.name), args.param_texts[p.name], param_help(p.name))
              ->type_name(p.type == md::ParamType::kInteger ? "INT" : "NUMBER");
    }
}

int run(const CliArgs& args) {
  const auto in_format = md::format_from_extension(args.input);
  const auto out_format = md::format_from_extension(args.output);
  if (!in_format) return fail("cannot tell the format of '" + args.input + "' (use " + extensions() + ")");
  if (!out_format) return fail("cannot tell the format of '" + args.output + "' (use " + extensions() + ")");
  md::ProcessOptions options;
  options.input_format = *in_format;
  const md::MethodSpec* method = args.method.empty() ? &md::default_method() : md::find_method(args.method);
  std::map<std::string, std::string, std::less<>> given;
  for (const auto& [name, option] : args.param_options)
    if (option->count() > 0) given[name] = args.param_texts.at(name);
  auto values = md::resolve_params(*method, given);
  if (!values.ok()) return fail(values.status().message());
  options.method = {method, std::move(values).value()};
  options.write.format = *out_format;
  options.write.draco = args.draco;
  options.write.draco_position_bits = args.draco_bits;
  std::string bytes;
  if (!md::read_file_bytes(args.input, bytes)) return fail("cannot read '" + args.input + "'");

  md::RunControl control;
  control.threads = args.threads;
  const bool show_progress = !args.quiet && isatty(STDERR_FILENO);
  if (show_progress)
    control.on_progress = [](const md::Progress& p) {
      if (std::string_view(p.stage) != "reading" && std::string_view(p.stage) != "writing") draw_progress(p);
    };
  auto result = md::process(std::move(bytes), options, control);
  if (show_progress) std::fprintf(stderr, "\n");
  if (!result.ok()) return fail(args.input + ": " + result.status().message());
  if (!md::write_file_bytes(args.output, result.value().bytes))
    return fail("cannot write '" + args.output + "'");
  if (!args.saliency_csv.empty() &&
      !md::write_file_bytes(args.saliency_csv, md::saliency_csv(result.value().outputs)))
    return fail("cannot write '" + args.saliency_csv + "'");

  const md::DocumentSummary& s = result.value().summary;
  if (!args.quiet)
    std::printf(
        "%s: %zu vertices (%zu welded), %zu faces, %zu crease, %zu corner, %d iterations, %.3f s, "
        "mean displacement %.6g\n",
        args.output.c_str(), s.vertices, s.welded_vertices, s.faces, s.crease, s.corner, s.iterations,
        s.seconds, s.mean_displacement);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  md::reexec_with_process_settings(argv);
  CliArgs args;
  CLI::App app{
      "meshdenoise: feature-preserving mesh denoising (adaptive by default; ntf: the normal tensor framework of "
      "Tsuchie & Higashi 2012)"};
  app.add_option("input", args.input, "input mesh (" + extensions() + ")")->required();
  app.add_option("output", args.output, "output mesh; the format follows the extension")->required();
  std::vector<std::string> names;
  std::string methods_help = "denoising method (default " + md::default_method().name + "):";
  for (const md::MethodSpec* m : md::all_methods()) {
    names.push_back(m->name);
    methods_help += "\n  " + m->name + ": " + m->summary;
  }
  app.add_option("--method", args.method, methods_help)->check(CLI::IsMember(names));
  add_param_options(app, args);
  app.add_option("--threads", args.threads,
                 "worker threads (0 = all cores; one for a mesh under 50,000 triangles, and for the "
                 "iterations where one thread is faster beside other work)")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str();
  app.add_option("--saliency-csv", args.saliency_csv,
                 "write per-vertex saliency, class and direction as CSV");
  app.add_flag("--draco", args.draco, "compress glTF output with KHR_draco_mesh_compression");
  app.add_option("--draco-position-bits", args.draco_bits, "Draco position quantisation bits (0 = lossless)")
      ->check(CLI::Range(0, 30))
      ->capture_default_str();
  app.add_flag("-q,--quiet", args.quiet, "no progress bar and no summary line");
  CLI11_PARSE(app, argc, argv);
  return run(args);
}
