// obj: Wavefront OBJ, positions and faces (off_obj.cpp); polygons are fan-triangulated on input.
#include "io/format_support.h"
#include "io/formats.h"
#include "io/simple_formats.h"

namespace md {

extern const FormatSpec k_obj_format;
constinit const FormatSpec k_obj_format = {
    "obj",
    "model/obj",
    false,
    "positions and triangles",
    false,
    [](std::string_view b) {  // OBJ has no magic; it is text
      if (b.substr(0, 4096).find('\0') == std::string_view::npos) return Status::Ok();
      return InvalidInput("not an OBJ file: it holds NUL bytes");
    },
    [](std::string_view bytes, const ReadLimits& limits) {
      return plain_document(read_obj(bytes, limits), MeshFormat::kObj);
    },
    [](const MeshDocument& doc, const std::vector<PartOutput>& outputs, const WriteOptions&)
        -> StatusOr<std::string> { return write_obj(concatenate(doc.parts, outputs).first); },
};

}  // namespace md
