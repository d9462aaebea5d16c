#include "io/formats.h"

#include <algorithm>
#include <cctype>
#include <string>

namespace md {

namespace {

bool starts_with(std::string_view bytes, std::string_view magic) {
  return bytes.substr(0, magic.size()) == magic;
}

// Skips blanks and '#' comment lines, as the text readers do.
std::string_view after_blanks_and_comments(std::string_view bytes) {
  std::size_t i = 0;
  while (i < bytes.size()) {
    if (std::isspace(static_cast<unsigned char>(bytes[i]))) {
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

Status glb_signature(std::string_view b) {
  return starts_with(b, "glTF") ? Status::Ok() : InvalidInput("not a GLB file: the magic 'glTF' is missing");
}
Status gltf_signature(std::string_view b) {
  if (starts_with(b, "\xEF\xBB\xBF")) b.remove_prefix(3);  // a UTF-8 byte order mark
  const std::size_t first = b.find_first_not_of(" \t\r\n");
  return first != std::string_view::npos && b[first] == '{'
             ? Status::Ok()
             : InvalidInput("not a glTF file: the JSON must start with '{'");
}
Status drc_signature(std::string_view b) {
  return starts_with(b, "DRACO") ? Status::Ok()
                                 : InvalidInput("not a Draco file: the magic 'DRACO' is missing");
}
Status off_signature(std::string_view b) {
  return starts_with(after_blanks_and_comments(b), "OFF")
             ? Status::Ok()
             : InvalidInput("not an OFF file: it must start with 'OFF'");
}
Status ply_signature(std::string_view b) {
  return starts_with(b, "ply") ? Status::Ok() : InvalidInput("not a PLY file: it must start with 'ply'");
}
Status obj_signature(std::string_view b) {  // OBJ has no magic; it is text
  return b.substr(0, 4096).find('\0') == std::string_view::npos
             ? Status::Ok()
             : InvalidInput("not an OBJ file: it holds NUL bytes");
}

const std::vector<FormatSpec> kFormats = {
    {MeshFormat::kGlb, "glb", "model/gltf-binary", true,
     "the whole glTF document; saliency as vertex attributes", glb_signature},
    {MeshFormat::kGltf, "gltf", "model/gltf+json", true,
     "the whole glTF document, buffers embedded; saliency as vertex attributes", gltf_signature},
    {MeshFormat::kDrc, "drc", "application/x-draco", true,
     "every Draco attribute; saliency as generic attributes", drc_signature},
    {MeshFormat::kOff, "off", "model/x-off", false, "positions and triangles", off_signature},
    {MeshFormat::kPly, "ply", "model/x-ply", false, "positions and triangles", ply_signature},
    {MeshFormat::kObj, "obj", "model/obj", false, "positions and triangles", obj_signature},
};

}  // namespace

const std::vector<FormatSpec>& all_formats() { return kFormats; }

const FormatSpec& format_spec(MeshFormat format) {
  for (const FormatSpec& f : kFormats)
    if (f.format == format) return f;
  return kFormats.front();  // every enumerator has a row (tested)
}

std::optional<MeshFormat> format_from_name(std::string_view name) {
  std::string lower(name);
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
  for (const FormatSpec& f : kFormats)
    if (lower == f.name) return f.format;
  return std::nullopt;
}

std::optional<MeshFormat> format_from_extension(std::string_view path) {
  const std::size_t dot = path.rfind('.');
  if (dot == std::string_view::npos) return std::nullopt;
  return format_from_name(path.substr(dot + 1));
}

std::optional<MeshFormat> format_from_content_type(std::string_view type) {
  type = type.substr(0, type.find(';'));
  while (!type.empty() && (type.back() == ' ' || type.back() == '\t')) type.remove_suffix(1);
  for (const FormatSpec& f : kFormats)
    if (type == f.content_type) return f.format;
  return std::nullopt;
}

const char* format_name(MeshFormat format) { return format_spec(format).name.data(); }
const char* content_type(MeshFormat format) { return format_spec(format).content_type.data(); }

std::string format_names(bool keeping_saliency_only) {
  std::string names;
  for (const FormatSpec& f : kFormats)
    if (f.keeps_saliency || !keeping_saliency_only)
      names += (names.empty() ? "" : ", ") + std::string(f.name);
  return names;
}

}  // namespace md
