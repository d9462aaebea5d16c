// The table of file formats. Each format is one file in core/io/formats/ that defines a
// `FormatSpec` named k_<file name>_format: its name, content type, what its writer keeps, a
// check of its first bytes, and its reader and writer. The build lists those files (core/
// CMakeLists.txt), so adding a format touches its own file (and its reader, writer and test).
// io, the CLI and the service (content types, output formats, GET /v1/info) read this table.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "util/status.h"

namespace md {

struct FormatSpec;
struct MeshDocument;
struct PartOutput;
struct ReadLimits;
struct WriteOptions;

// A format: a handle on its row of the table. The built-in ones have names for the code that
// treats one of them specially (glb is the service's output for formats without saliency, OFF
// what a bare mesh is written as); any other is found by name.
class MeshFormat {
 public:
  static const MeshFormat kGlb, kGltf, kDrc, kOff, kPly, kObj;
  constexpr explicit MeshFormat(const FormatSpec* spec) : spec_(spec) {}
  const FormatSpec& spec() const { return *spec_; }
  bool operator==(const MeshFormat& other) const = default;

 private:
  const FormatSpec* spec_;
};

struct FormatSpec {
  std::string_view name;          // "glb": the `format` field, the `output` value and the file extension
  std::string_view content_type;  // what the service answers with and accepts
  // The writer stores the §5 saliency and keeps the rest of the input (the glTF scene, the Draco
  // attributes); the service offers these as outputs.
  bool keeps_saliency;
  std::string_view keeps;  // what the writer keeps of the input, in words
  // The first bytes alone tell this format (a magic number), so an upload sent as
  // application/octet-stream is taken as this format when they match.
  bool identified_by_magic;
  // A quick look at the first bytes, cheap enough for an HTTP connection thread: kInvalidInput
  // when `bytes` cannot be this format. Reading the file is the real check.
  Status (*check_signature)(std::string_view bytes);
  StatusOr<MeshDocument> (*read)(std::string_view bytes, const ReadLimits& limits);
  // `outputs` are checked against the document's parts before this is called.
  StatusOr<std::string> (*write)(const MeshDocument& doc, const std::vector<PartOutput>& outputs,
                                 const WriteOptions& options);
};

const std::vector<MeshFormat>& all_formats();  // ordered by file name
const FormatSpec& format_spec(MeshFormat format);
std::optional<MeshFormat> format_from_name(std::string_view name);          // "glb", "GLB", ...
std::optional<MeshFormat> format_from_extension(std::string_view path);     // "scan.glb" -> glb
std::optional<MeshFormat> format_from_content_type(std::string_view type);  // parameters after ';' ignored
const char* format_name(MeshFormat format);
const char* content_type(MeshFormat format);
// The names of every format, or of those that keep the saliency (the service's outputs).
std::vector<std::string> format_name_list(bool keeping_saliency_only = false);
// The same joined, "drc, glb, gltf", for messages and help.
std::string format_names(bool keeping_saliency_only = false, std::string_view separator = ", ");

}  // namespace md
