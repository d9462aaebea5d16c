// meshdenoise-render OUT.png IN [IN ...]: draws meshes side by side to a PNG without a display.
// Flat shading, a fixed camera from the first mesh's bounding box (so tiles are comparable),
// and an optional colouring: by feature class (surface grey, crease blue, corner red, computed
// as ALGORITHM.md §5 does) or by face-normal error against a ground truth (--truth).
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "denoise/tensor_field.h"
#include "io/file_bytes.h"
#include "io/mesh_io.h"
#include "mesh/weld.h"
#include "render/raster.h"

namespace {

using md::Vec3;

Vec3 class_colour(md::FeatureClass c) {
  switch (c) {
    case md::FeatureClass::kSurface:
      return {0.78, 0.78, 0.78};
    case md::FeatureClass::kCrease:
      return {0.20, 0.40, 0.95};
    case md::FeatureClass::kCorner:
      return {0.95, 0.15, 0.10};
    default:
      return {0.2, 0.9, 0.2};
  }
}

Vec3 error_colour(double degrees, double max_degrees) {  // blue (0) -> yellow -> red (max)
  const double t = std::clamp(degrees / max_degrees, 0.0, 1.0);
  return t < 0.5 ? Vec3(2 * t, 2 * t, 1 - 2 * t) : Vec3(1, 2 - 2 * t, 0);
}

md::TriMesh load(const std::string& path) {
  std::string bytes;
  const auto format = md::format_from_extension(path);
  if (!format) throw std::runtime_error("unknown format: " + path);
  if (!md::read_file_bytes(path, bytes)) throw std::runtime_error("cannot read " + path);
  auto doc = md::read_mesh(bytes, *format);
  if (!doc.ok()) throw std::runtime_error(path + ": " + doc.status().message());
  md::TriMesh all;  // parts concatenated
  for (const md::TriMesh& part : doc.value().parts) {
    const uint32_t base = static_cast<uint32_t>(all.positions.size());
    all.positions.insert(all.positions.end(), part.positions.begin(), part.positions.end());
    for (const md::Triangle& t : part.triangles)
      all.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  }
  return all;
}

}  // namespace

int main(int argc, char** argv) {
  std::string output, colouring = "none", truth_path;
  std::vector<std::string> inputs;
  int size = 640;
  double crease_angle = 10.0, max_error = 20.0;
  CLI::App app{"meshdenoise-render: meshes side by side to PNG (flat shading, fixed camera)"};
  app.add_option("output", output, "PNG file")->required();
  app.add_option("inputs", inputs, "meshes, drawn left to right")->required();
  app.add_option("--color", colouring, "none, class (feature class) or error (needs --truth)")
      ->check(CLI::IsMember({"none", "class", "error"}))
      ->capture_default_str();
  app.add_option("--truth", truth_path, "ground truth with the same triangles, for --color error");
  app.add_option("--size", size, "tile size in pixels")->check(CLI::Range(64, 4096))->capture_default_str();
  app.add_option("--crease-angle", crease_angle, "for --color class")->capture_default_str();
  app.add_option("--max-error", max_error, "degrees shown red in --color error")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  try {
    std::vector<md::TriMesh> meshes;
    for (const std::string& p : inputs) meshes.push_back(load(p));
    const md::TriMesh truth = truth_path.empty() ? md::TriMesh{} : load(truth_path);
    if (colouring == "error" && truth.face_count() == 0)
      throw std::runtime_error("--color error needs --truth");
    const md::Camera cam = md::camera_for(meshes[0]);
    md::Image img(size * static_cast<int>(meshes.size()), size);
    for (std::size_t i = 0; i < meshes.size(); ++i) {
      const md::TriMesh& m = meshes[i];
      const int x0 = static_cast<int>(i) * size;
      if (colouring == "class") {
        const md::WeldedMesh welded = md::weld_by_position(m);
        const auto classes = md::scatter_to_original(md::compute_saliency(welded.mesh, crease_angle).classes,
                                                     welded.to_welded);
        md::draw(m, cam, img, x0, size, [&](std::size_t f, const Vec3& w) {
          int corner;
          w.maxCoeff(&corner);  // the class of the nearest vertex
          return class_colour(classes[m.triangles[f][corner]]);
        });
      } else if (colouring == "error") {
        if (truth.face_count() != m.face_count())
          throw std::runtime_error("--truth has other triangles than " + inputs[i]);
        const std::vector<Vec3> nm = md::face_normals(m), nt = md::face_normals(truth);
        md::draw(m, cam, img, x0, size, [&](std::size_t f, const Vec3&) {
          return error_colour(std::acos(std::clamp(nm[f].dot(nt[f]), -1.0, 1.0)) * 180 / M_PI, max_error);
        });
      } else {
        md::draw(m, cam, img, x0, size, [](std::size_t, const Vec3&) { return Vec3(0.8, 0.8, 0.8); });
      }
    }
    auto png = md::encode_png(img);
    if (!png.ok() || !md::write_file_bytes(output, png.value()))
      throw std::runtime_error("cannot write " + output);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "meshdenoise-render: %s\n", e.what());
    return 1;
  }
  return 0;
}
