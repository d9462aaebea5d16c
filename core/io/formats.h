// The table of file formats: one row per format, read by io, the CLI and the service (content
// types, the formats the service writes, GET /v1/info), so no list of formats is kept elsewhere.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "util/status.h"

namespace md {

enum class MeshFormat { kGlb, kGltf, kDrc, kOff, kPly, kObj };

struct FormatSpec {
  MeshFormat format;
  std::string_view name;          // "glb": the `format` field, the `output` value and the file extension
  std::string_view content_type;  // what the service answers with and accepts
  // The writer stores the §5 saliency and keeps the rest of the input (the glTF scene, the Draco
  // attributes); the service offers these as outputs.
  bool keeps_saliency;
  std::string_view keeps;  // what the writer keeps of the input, in words
  // A quick look at the first bytes, cheap enough for an HTTP connection thread: kInvalidInput
  // when `bytes` cannot be this format. Reading the file is the real check.
  Status (*check_signature)(std::string_view bytes);
};

const std::vector<FormatSpec>& all_formats();
const FormatSpec& format_spec(MeshFormat format);
std::optional<MeshFormat> format_from_name(std::string_view name);          // "glb", "GLB", ...
std::optional<MeshFormat> format_from_extension(std::string_view path);     // "scan.glb" -> kGlb
std::optional<MeshFormat> format_from_content_type(std::string_view type);  // parameters after ';' ignored
const char* format_name(MeshFormat format);
const char* content_type(MeshFormat format);
// "glb, gltf, drc" (every format, or those that keep the saliency) for messages and help.
std::string format_names(bool keeping_saliency_only = false);

}  // namespace md
