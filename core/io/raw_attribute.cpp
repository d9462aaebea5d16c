#include "io/raw_attribute.h"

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

}  // namespace md
