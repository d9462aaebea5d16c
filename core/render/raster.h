// A small software rasteriser for pictures without a display (meshdenoise-render, the service's
// preview.png): an orthographic camera framing a box, flat two-sided shading with a depth
// buffer, and PNG encoding. Pictures of one camera are comparable tile to tile.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "mesh/tri_mesh.h"
#include "util/status.h"

namespace md {

struct Camera {
  Vec3 center, right, up, forward;  // orthographic: forward points into the screen
  double half_extent = 1;           // half the side of the square seen
};

// Looking down from front-right-above at the whole of `mesh`.
Camera camera_for(const TriMesh& mesh);

struct Image {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  // row-major, 3 bytes a pixel
  std::vector<double> depth;
  Image(int w, int h, uint8_t background = 255)
      : width(w),
        height(h),
        rgb(3 * std::size_t(w) * h, background),
        depth(std::size_t(w) * h, std::numeric_limits<double>::infinity()) {}
};

// The image as a PNG file's bytes.
StatusOr<std::string> encode_png(const Image& image);

// Rasterises `mesh` into the square tile of side `tile` at x offset `x0`; `colour(face,
// barycentric)` gives the albedo, shaded by the face's angle to a light beside the camera.
template <typename Colour>
void draw(const TriMesh& mesh, const Camera& cam, Image& img, int x0, int tile, Colour colour) {
  const Vec3 light = (-cam.forward + 0.5 * cam.up + 0.3 * cam.right).normalized();
  std::vector<Eigen::Vector3d> screen(mesh.vertex_count());
  for (std::size_t v = 0; v < mesh.vertex_count(); ++v) {
    const Vec3 d = mesh.positions[v] - cam.center;
    screen[v] = {x0 + (0.5 + 0.5 * d.dot(cam.right) / cam.half_extent) * tile,
                 (0.5 - 0.5 * d.dot(cam.up) / cam.half_extent) * img.height, d.dot(cam.forward)};
  }
  for (std::size_t f = 0; f < mesh.face_count(); ++f) {
    const Triangle& t = mesh.triangles[f];
    const Vec3 n =
        (mesh.positions[t[1]] - mesh.positions[t[0]]).cross(mesh.positions[t[2]] - mesh.positions[t[0]]);
    if (n.squaredNorm() == 0.0) continue;
    const double shade = 0.25 + 0.75 * std::abs(n.normalized().dot(light));  // two-sided flat shading
    const Eigen::Vector3d &a = screen[t[0]], &b = screen[t[1]], &c = screen[t[2]];
    const double area = (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
    if (area == 0.0 || !std::isfinite(area)) continue;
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
        const std::size_t at = std::size_t(y) * img.width + x;
        if (z >= img.depth[at]) continue;
        img.depth[at] = z;
        const Vec3 rgb = shade * colour(f, Vec3(w0, w1, w2));
        for (int k = 0; k < 3; ++k)
          img.rgb[3 * at + k] = static_cast<uint8_t>(std::clamp(rgb[k], 0.0, 1.0) * 255);
      }
    }
  }
}

}  // namespace md
