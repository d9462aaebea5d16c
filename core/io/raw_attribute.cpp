#include "io/raw_attribute.h"

#include <cstring>

#include "io/mesh_io.h"

namespace md {

std::size_t component_size(int component_type) {
  switch (component_type) {
    case kByte:
    case kUnsignedByte:
      return 1;
    case kShort:
    case kUnsignedShort:
      return 2;
    case kInt:
    case kUnsignedInt:
    case kFloat:
      return 4;
    default:
      return 0;
  }
}

bool is_saliency_semantic(std::string_view s) {
  return s == "_SALIENCY" || s == "_FEATURE_CLASS" || s == "_PRINCIPAL_DIR";
}

RawAttribute feature_class_attribute(const VertexSaliency& s) {
  RawAttribute a{
      "_FEATURE_CLASS", -1, kUnsignedByte, 1, s.classes.size(), std::vector<uint8_t>(s.classes.size())};
  for (std::size_t i = 0; i < a.count; ++i) a.bytes[i] = static_cast<uint8_t>(s.classes[i]);
  return a;
}

std::optional<VertexSaliency> read_saliency(const MeshDocument& doc, std::size_t part) {
  if (doc.state == nullptr || part >= doc.parts.size()) return std::nullopt;
  bool had_normals = false;
  const std::size_t n = doc.parts[part].positions.size();
  const RawAttribute *triples = nullptr, *classes = nullptr;
  for (const RawAttribute& a : doc.state->attributes_of(part, had_normals)) {
    if (a.semantic == "_SALIENCY" && a.component_type == kFloat && a.components == 3 && a.count == n)
      triples = &a;
    if (a.semantic == "_FEATURE_CLASS" && a.component_type == kUnsignedByte && a.components == 1 &&
        a.count == n)
      classes = &a;
  }
  if (triples == nullptr && classes == nullptr) return std::nullopt;
  VertexSaliency s;
  s.saliency.assign(n, Vec3::Zero());
  s.classes.assign(n, FeatureClass::kNone);
  for (std::size_t v = 0; triples && v < n; ++v) {
    float xyz[3];
    std::memcpy(xyz, triples->bytes.data() + 12 * v, sizeof xyz);
    s.saliency[v] = Vec3(xyz[0], xyz[1], xyz[2]);
  }
  for (std::size_t v = 0; classes && v < n; ++v) {
    const uint8_t c = classes->bytes[v];
    s.classes[v] = c <= 2 ? static_cast<FeatureClass>(c) : FeatureClass::kNone;
  }
  return s;
}

}  // namespace md
