// ply: the Polygon File Format, ASCII or binary in, binary little-endian out (ply.cpp).
#include "io/format_support.h"
#include "io/formats.h"
#include "io/simple_formats.h"

namespace md {

extern const FormatSpec k_ply_format;
constinit const FormatSpec k_ply_format = {
    "ply",
    "model/x-ply",
    false,
    "positions and triangles",
    false,
    [](std::string_view b) {
      return b.substr(0, 3) == "ply" ? Status::Ok()
                                     : InvalidInput("not a PLY file: it must start with 'ply'");
    },
    [](std::string_view bytes, const ReadLimits& limits) {
      return plain_document(read_ply(bytes, limits), MeshFormat::kPly);
    },
    [](const MeshDocument& doc, const std::vector<PartOutput>& outputs, const WriteOptions&)
        -> StatusOr<std::string> { return write_ply(concatenate(doc.parts, outputs).first); },
};

}  // namespace md
