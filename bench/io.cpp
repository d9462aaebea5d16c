// bench/io: reading and writing a generated noisy cube (default the 3.7M-triangle one of
// bench/speed) in .glb and .drc, each timed once (the files are tens to hundreds of MB, so one
// run is long enough to be steady). --keep DIR leaves scan.glb and scan.drc there (for timing
// the CLI end to end, e.g. under /usr/bin/time -v for its peak memory).
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>

#include "bench_common.h"
#include "io/file_bytes.h"
#include "io/mesh_io.h"
#include "mesh/shapes.h"
#include "util/process_settings.h"

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

}  // namespace

int main(int argc, char** argv) {
  md::reexec_with_process_settings(argv);
  CLI::App app{"mesh I/O speed on a generated noisy cube"};
  int grid = 555;  // 12 n^2 triangles: 555 -> 3.7M
  std::string keep;
  app.add_option("--grid", grid, "cube resolution n (12 n^2 triangles)")->check(CLI::Range(2, 2000));
  app.add_option("--keep", keep, "folder to leave scan.glb and scan.drc in");
  CLI11_PARSE(app, argc, argv);
  std::printf("bench/io: %s\n", md::bench::machine_line(1).c_str());

  md::MeshDocument doc;
  doc.parts.push_back(md::shapes::add_noise(md::shapes::grid_cube(grid), 0.2, 7));
  const std::size_t triangles = doc.parts[0].face_count();
  const md::PartOutput plain = md::unscored_output(doc.parts[0].positions);  // every attribute a job writes

  std::printf("| format | triangles | bytes | write s | read s |\n|---|---|---|---|---|\n");
  for (md::MeshFormat format : {md::MeshFormat::kGlb, md::MeshFormat::kDrc}) {
    md::WriteOptions options;
    options.format = format;
    auto t0 = Clock::now();
    const std::string bytes = md::write_mesh(doc, {plain}, options).value();
    const double write_s = seconds_since(t0);
    t0 = Clock::now();
    const md::MeshDocument back = md::read_mesh(bytes, format).value();
    const double read_s = seconds_since(t0);
    if (back.parts.empty() || back.parts[0].face_count() != triangles)
      std::printf("(read back the wrong mesh)\n");
    std::printf("| %s | %zu | %zu | %.3f | %.3f |\n", md::format_name(format), triangles, bytes.size(),
                write_s, read_s);
    if (!keep.empty())
      md::write_file_bytes(
          (std::filesystem::path(keep) / (std::string("scan.") + md::format_name(format))).string(), bytes);
  }
  return 0;
}
