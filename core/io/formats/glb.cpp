// glb: binary glTF 2.0 (tinygltf, behind our own bounds checks: gltf_reader.cpp).
#include "io/formats.h"
#include "io/gltf_model.h"

namespace md {

extern const FormatSpec k_glb_format;
constinit const FormatSpec k_glb_format = {
    "glb",
    "model/gltf-binary",
    true,
    "the whole glTF document; saliency as vertex attributes",
    true,
    [](std::string_view b) {
      return b.substr(0, 4) == "glTF" ? Status::Ok()
                                      : InvalidInput("not a GLB file: the magic 'glTF' is missing");
    },
    [](std::string_view bytes, const ReadLimits& limits) { return read_gltf(bytes, true, limits); },
    write_gltf_document,
};

}  // namespace md
