#include "io/formats.h"

#include <algorithm>
#include <cctype>

namespace md {

extern const FormatSpec k_glb_format, k_gltf_format, k_drc_format, k_off_format, k_ply_format, k_obj_format;
constinit const MeshFormat MeshFormat::kGlb{&k_glb_format};
constinit const MeshFormat MeshFormat::kGltf{&k_gltf_format};
constinit const MeshFormat MeshFormat::kDrc{&k_drc_format};
constinit const MeshFormat MeshFormat::kOff{&k_off_format};
constinit const MeshFormat MeshFormat::kPly{&k_ply_format};
constinit const MeshFormat MeshFormat::kObj{&k_obj_format};

// The list the build generates from core/io/formats/*.cpp (format_list.cpp.in).
const std::vector<MeshFormat>& registered_formats();

const std::vector<MeshFormat>& all_formats() { return registered_formats(); }

const FormatSpec& format_spec(MeshFormat format) { return format.spec(); }

std::optional<MeshFormat> format_from_name(std::string_view name) {
  std::string lower(name);
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
  for (MeshFormat f : all_formats())
    if (lower == f.spec().name) return f;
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
  for (MeshFormat f : all_formats())
    if (type == f.spec().content_type) return f;
  return std::nullopt;
}

const char* format_name(MeshFormat format) { return format.spec().name.data(); }
const char* content_type(MeshFormat format) { return format.spec().content_type.data(); }

std::vector<std::string> format_name_list(bool keeping_saliency_only) {
  std::vector<std::string> names;
  for (MeshFormat f : all_formats())
    if (f.spec().keeps_saliency || !keeping_saliency_only) names.emplace_back(f.spec().name);
  return names;
}

std::string format_names(bool keeping_saliency_only, std::string_view separator) {
  std::string joined;
  for (const std::string& name : format_name_list(keeping_saliency_only))
    joined += (joined.empty() ? "" : std::string(separator)) + name;
  return joined;
}

}  // namespace md
