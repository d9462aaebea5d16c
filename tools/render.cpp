// meshdenoise-render OUT.png IN [IN ...]: draws meshes side by side to a PNG without a display.
// Flat shading, a fixed camera from the first mesh's bounding box (so tiles are comparable),
// and an optional colouring: by feature class (surface grey, crease blue, corner red, computed
// as ALGORITHM.md §5 does) or by face-normal error against a ground truth (--truth).
#include <stb_image_write.h>
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "denoise/tensor_field.h"
#include "io/file_bytes.h"
#include "io/mesh_io.h"
#include "mesh/weld.h"

namespace {

using md::Vec3;

struct Camera {
  Vec3 center, right, up, forward;  // orthographic: forward points into the screen
  double half_extent = 1;
};

Camera camera_for(const md::TriMesh& mesh) {
  Eigen::AlignedBox3d box;
  for (const Vec3& p : mesh.positions) box.extend(p);
  Camera c;
  c.center = box.center();
  c.forward = Vec3(-1.0, -0.8, -1.4).normalized();  // looking down from front-right-above
  c.right = c.forward.cross(Vec3(0, 1, 0)).normalized();
  c.up = c.right.cross(c.forward);
  c.half_extent = 0.42 * box.diagonal().norm();
  return c;
}

struct Image {
  int width, height;
  std::vector<unsigned char> rgb;
  std::vector<double> depth;
  Image(int w, int h)
      : width(w), height(h), rgb(3 * w * h, 255), depth(w * h, std::numeric_limits<double>::infinity()) {}
};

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

// Rasterises `mesh` into the tile at x offset `x0`; `colour(face, barycentric)` gives the albedo.
template <typename Colour>
void draw(const md::TriMesh& mesh, const Camera& cam, Image& img, int x0, int tile, Colour colour) {
  const Vec3 light = (-cam.forward + 0.5 * cam.up + 0.3 * cam.right).normalized();
  std::vector<Eigen::Vector3d> screen(mesh.vertex_count());
  for (std::size_t v = 0; v < mesh.vertex_count(); ++v) {
    const Vec3 d = mesh.positions[v] - cam.center;
    screen[v] = {x0 + (0.5 + 0.5 * d.dot(cam.right) / cam.half_extent) * tile,
                 (0.5 - 0.5 * d.dot(cam.up) / cam.half_extent) * img.height, d.dot(cam.forward)};
  }
  for (std::size_t f = 0; f < mesh.face_count(); ++f) {
    const md::Triangle& t = mesh.triangles[f];
    const Vec3 n =
        (mesh.positions[t[1]] - mesh.positions[t[0]]).cross(mesh.positions[t[2]] - mesh.positions[t[0]]);
    if (n.squaredNorm() == 0.0) continue;
    const double shade = 0.25 + 0.75 * std::abs(n.normalized().dot(light));  // two-sided flat shading
    const Eigen::Vector3d &a = screen[t[0]], &b = screen[t[1]], &c = screen[t[2]];
    const double area = (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
    if (area == 0.0) continue;
    const int xmin = std::max(x0, int(std::floor(std::min({a.x(), b.x(), c.x()}))));
    const int xmax = std::min(x0 + tile - 1, int(std::ceil(std::max({a.x(), b.x(), c.x()}))));
    const int ymin = std::max(0, int(std::floor(std::min({a.y(), b.y(), c.y()}))));
    const int ymax = std::min(img.height - 1, int(std::ceil(std::max({a.y(), b.y(), c.y()}))));
    for (int y = ymin; y <= ymax; ++y) {
      for (int x = xmin; x <= xmax; ++x) {
        const double px = x + 0.5, py = y + 0.5;
        const double w0 = ((b.x() - px) * (c.y() - py) - (b.y() - py) * (c.x() - px)) / area;
        const double w1 = ((c.x() - px) * (a.y() - py) - (c.y() - py) * (a.x() - px)) / area;
        const double w2 = 1.0 - w0 - w1;
        if (w0 < 0 || w1 < 0 || w2 < 0) continue;
        const double z = w0 * a.z() + w1 * b.z() + w2 * c.z();
        const int at = y * img.width + x;
        if (z >= img.depth[at]) continue;
        img.depth[at] = z;
        const Vec3 rgb = shade * colour(f, Vec3(w0, w1, w2));
        for (int k = 0; k < 3; ++k)
          img.rgb[3 * at + k] = static_cast<unsigned char>(std::clamp(rgb[k], 0.0, 1.0) * 255);
      }
    }
  }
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
    const Camera cam = camera_for(meshes[0]);
    Image img(size * static_cast<int>(meshes.size()), size);
    for (std::size_t i = 0; i < meshes.size(); ++i) {
      const md::TriMesh& m = meshes[i];
      const int x0 = static_cast<int>(i) * size;
      if (colouring == "class") {
        const md::WeldedMesh welded = md::weld_by_position(m);
        const auto classes = md::scatter_to_original(md::compute_saliency(welded.mesh, crease_angle).classes,
                                                     welded.to_welded);
        draw(m, cam, img, x0, size, [&](std::size_t f, const Vec3& w) {
          int corner;
          w.maxCoeff(&corner);  // the class of the nearest vertex
          return class_colour(classes[m.triangles[f][corner]]);
        });
      } else if (colouring == "error") {
        if (truth.face_count() != m.face_count())
          throw std::runtime_error("--truth has other triangles than " + inputs[i]);
        const std::vector<Vec3> nm = md::face_normals(m), nt = md::face_normals(truth);
        draw(m, cam, img, x0, size, [&](std::size_t f, const Vec3&) {
          return error_colour(std::acos(std::clamp(nm[f].dot(nt[f]), -1.0, 1.0)) * 180 / M_PI, max_error);
        });
      } else {
        draw(m, cam, img, x0, size, [](std::size_t, const Vec3&) { return Vec3(0.8, 0.8, 0.8); });
      }
    }
    if (!stbi_write_png(output.c_str(), img.width, img.height, 3, img.rgb.data(), 3 * img.width))
      throw std::runtime_error("cannot write " + output);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "meshdenoise-render: %s\n", e.what());
    return 1;
  }
  return 0;
}
