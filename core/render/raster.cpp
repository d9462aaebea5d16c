#include "render/raster.h"

#include <stb_image_write.h>

namespace md {

Camera camera_for(const TriMesh& mesh) {
  Eigen::AlignedBox3d box;
  for (const Vec3& p : mesh.positions) box.extend(p);
  Camera c;
  c.forward = Vec3(-1.0, -0.8, -1.4).normalized();  // looking down from front-right-above
  c.right = c.forward.cross(Vec3(0, 1, 0)).normalized();
  c.up = c.right.cross(c.forward);
  c.center = box.isEmpty() ? Vec3(Vec3::Zero()) : Vec3(box.center());
  c.half_extent = box.isEmpty() ? 1.0 : std::max(0.42 * box.diagonal().norm(), 1e-12);
  return c;
}

StatusOr<std::string> encode_png(const Image& image) {
  std::string png;
  const auto append = [](void* out, void* data, int size) {
    static_cast<std::string*>(out)->append(static_cast<const char*>(data), static_cast<std::size_t>(size));
  };
  if (!stbi_write_png_to_func(append, &png, image.width, image.height, 3, image.rgb.data(), 3 * image.width))
    return Status(StatusCode::kInternal, "cannot encode the picture as PNG");
  return png;
}

}  // namespace md
