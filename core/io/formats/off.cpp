// off: the Object File Format (off_obj.cpp); polygons are fan-triangulated on input.
#include "io/format_support.h"
#include "io/formats.h"
#include "io/simple_formats.h"

namespace md {

namespace {

// Skips blanks and '#' comment lines, as the reader does.
std::string_view after_blanks_and_comments(std::string_view bytes) {
  std::size_t i = 0;
  while (i < bytes.size()) {
    if (bytes[i] == ' ' || bytes[i] == '\t' || bytes[i] == '\r' || bytes[i] == '\n') {
      ++i;
    } else if (bytes[i] == '#') {
      const std::size_t eol = bytes.find('\n', i);
      i = eol == std::string_view::npos ? bytes.size() : eol + 1;
    } else {
      break;
    }
  }
  return bytes.substr(i);
}

}  // namespace

extern const FormatSpec k_off_format;
constinit const FormatSpec k_off_format = {
    "off",
    "model/x-off",
    false,
    "positions and triangles",
    false,
    [](std::string_view b) {
      if (after_blanks_and_comments(b).substr(0, 3) == "OFF") return Status::Ok();
      return InvalidInput("not an OFF file: it must start with 'OFF'");
    },
    [](std::string_view bytes, const ReadLimits& limits) {
      return plain_document(read_off(bytes, limits), MeshFormat::kOff);
    },
    [](const MeshDocument& doc, const std::vector<PartOutput>& outputs, const WriteOptions&)
        -> StatusOr<std::string> { return write_off(concatenate(doc.parts, outputs).first); },
};

}  // namespace md
