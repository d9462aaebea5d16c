#include "render/preview.h"

#include "render/raster.h"

namespace md {

namespace {

// surface, crease, corner, none: as the page draws them.
const Vec3 kSurface(0.72, 0.74, 0.77), kCrease(0.91, 0.35, 0.12), kCorner(0.10, 0.35, 0.85),
    kNoClass(0.15, 0.15, 0.15);

Vec3 class_colour(FeatureClass c) {
  switch (c) {
    case FeatureClass::kSurface:
      return kSurface;
    case FeatureClass::kCrease:
      return kCrease;
    case FeatureClass::kCorner:
      return kCorner;
    default:
      return kNoClass;
  }
}

// The (surface, crease, corner) saliency triple as the mix of the three class colours.
Vec3 saliency_colour(const Vec3& s) {
  const double sum = s.sum();
  if (!(sum > 0.0)) return kNoClass;
  return (s.x() * kSurface + s.y() * kCrease + s.z() * kCorner) / sum;
}

}  // namespace

std::optional<PreviewColour> preview_colour_from_name(std::string_view name) {
  if (name == "class") return PreviewColour::kClass;
  if (name == "saliency") return PreviewColour::kSaliency;
  if (name == "plain") return PreviewColour::kPlain;
  return std::nullopt;
}

StatusOr<std::string> render_preview(const MeshDocument& doc, const PreviewOptions& options) {
  // All parts as one mesh (one camera for the whole file), each vertex with its colour.
  TriMesh all;
  std::vector<Vec3> colours;
  for (std::size_t p = 0; p < doc.parts.size(); ++p) {
    const TriMesh& part = doc.parts[p];
    const uint32_t base = static_cast<uint32_t>(all.positions.size());
    all.positions.insert(all.positions.end(), part.positions.begin(), part.positions.end());
    for (const Triangle& t : part.triangles) all.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
    std::optional<VertexSaliency> s;
    if (options.colour != PreviewColour::kPlain) {
      s = read_saliency(doc, p);
      if (!s) return Unprocessable("the mesh carries no saliency to colour by; ask for color=plain");
    }
    for (std::size_t v = 0; v < part.positions.size(); ++v)
      colours.push_back(options.colour == PreviewColour::kPlain   ? kSurface
                        : options.colour == PreviewColour::kClass ? class_colour(s->classes[v])
                                                                  : saliency_colour(s->saliency[v]));
  }
  Image image(options.size, options.size, 233);
  draw(all, camera_for(all), image, 0, options.size, [&](std::size_t f, const Vec3& w) {
    int nearest;
    w.maxCoeff(&nearest);  // the colour of the nearest vertex: classes stay crisp
    return colours[all.triangles[f][nearest]];
  });
  return encode_png(image);
}

}  // namespace md
