// Internal to io: a vertex attribute carried through from the input unchanged, whatever format
// it came from (glTF accessor, Draco attribute), and the saliency attributes of §5 as both
// writers store them. Format-neutral: no tinygltf, no Draco here.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "mesh/vertex_saliency.h"

namespace md {

// Component types by their glTF codes (the same numbers as TINYGLTF_COMPONENT_TYPE_*).
enum ComponentType : int {
  kByte = 5120,
  kUnsignedByte = 5121,
  kShort = 5122,
  kUnsignedShort = 5123,
  kInt = 5124,
  kUnsignedInt = 5125,
  kFloat = 5126,
};
std::size_t component_size(int component_type);  // 0 for an unknown type

// One vertex attribute of a part, dense (sparse applied, Draco decoded). The writers write these
// back unchanged in the part's vertex order.
struct RawAttribute {
  std::string semantic;    // "TEXCOORD_0", "COLOR_0", "_CUSTOM", ...
  int accessor = -1;       // glTF input: the accessor (name, normalized flag, min/max come from it)
  int component_type = 0;  // ComponentType
  int components = 0;      // 1..16
  std::size_t count = 0;
  std::vector<uint8_t> bytes;  // count * components * component size, tightly packed
};

// The saliency attributes meshdenoise writes: _SALIENCY, _FEATURE_CLASS, _PRINCIPAL_DIR. The
// writers replace any the input had.
bool is_saliency_semantic(std::string_view semantic);
// _FEATURE_CLASS of `s` (one unsigned byte per vertex, the FeatureClass values).
RawAttribute feature_class_attribute(const VertexSaliency& s);

}  // namespace md
