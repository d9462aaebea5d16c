// gltf: glTF 2.0 JSON with embedded buffers (external files are refused: gltf_reader.cpp).
#include "io/formats.h"
#include "io/gltf_model.h"

namespace md {

extern const FormatSpec k_gltf_format;
constinit const FormatSpec k_gltf_format = {
    "gltf",
    "model/gltf+json",
    true,
    "the whole glTF document, buffers embedded; saliency as vertex attributes",
    false,
    [](std::string_view b) {
      if (b.substr(0, 3) == "\xEF\xBB\xBF") b.remove_prefix(3);  // a UTF-8 byte order mark
      const std::size_t first = b.find_first_not_of(" \t\r\n");
      if (first != std::string_view::npos && b[first] == '{') return Status::Ok();
      return InvalidInput("not a glTF file: the JSON must start with '{'");
    },
    [](std::string_view bytes, const ReadLimits& limits) { return read_gltf(bytes, false, limits); },
    write_gltf_document,
};

}  // namespace md
