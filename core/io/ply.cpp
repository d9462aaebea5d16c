// PLY (ASCII, binary little- and big-endian): vertex x/y/z and the face vertex list are read;
// every other element and property is parsed past and ignored.
#include <algorithm>
#include <bit>
#include <cstring>
#include <string>
#include <vector>

#include "io/simple_formats.h"
#include "io/text_scanner.h"

namespace md {

namespace {

enum class PlyType { kInt8, kUInt8, kInt16, kUInt16, kInt32, kUInt32, kFloat32, kFloat64, kInvalid };

PlyType parse_type(std::string_view t) {
  if (t == "char" || t == "int8") return PlyType::kInt8;
  if (t == "uchar" || t == "uint8") return PlyType::kUInt8;
  if (t == "short" || t == "int16") return PlyType::kInt16;
  if (t == "ushort" || t == "uint16") return PlyType::kUInt16;
  if (t == "int" || t == "int32") return PlyType::kInt32;
  if (t == "uint" || t == "uint32") return PlyType::kUInt32;
  if (t == "float" || t == "float32") return PlyType::kFloat32;
  if (t == "double" || t == "float64") return PlyType::kFloat64;
  return PlyType::kInvalid;
}

std::size_t type_size(PlyType t) {
  switch (t) {
    case PlyType::kInt8:
    case PlyType::kUInt8:
      return 1;
    case PlyType::kInt16:
    case PlyType::kUInt16:
      return 2;
    case PlyType::kInt32:
    case PlyType::kUInt32:
    case PlyType::kFloat32:
      return 4;
    default:
      return 8;
  }
}

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::kInvalid;
  PlyType count_type = PlyType::kInvalid;  // list properties only
  bool is_list = false;
};

struct PlyElement {
  std::string name;
  uint64_t count = 0;
  std::vector<PlyProperty> properties;
};

enum class PlyEncoding { kAscii, kLittle, kBig };

struct PlyHeader {
  PlyEncoding encoding = PlyEncoding::kAscii;
  std::vector<PlyElement> elements;
  std::size_t body_offset = 0;
};

StatusOr<PlyHeader> parse_header(std::string_view bytes) {
  const std::size_t end = bytes.find("end_header");
  if (bytes.substr(0, 3) != "ply" || end == std::string_view::npos)
    return InvalidInput("not a PLY file: it must start with 'ply' and have an 'end_header' line");
  PlyHeader h;
  TextScanner in(bytes.substr(0, end));
  in.line();
  bool have_format = false;
  while (!in.at_end()) {
    TextScanner line(in.line());
    const std::string_view key = line.token();
    if (key == "format") {
      const std::string_view f = line.token();
      if (f == "ascii")
        h.encoding = PlyEncoding::kAscii;
      else if (f == "binary_little_endian")
        h.encoding = PlyEncoding::kLittle;
      else if (f == "binary_big_endian")
        h.encoding = PlyEncoding::kBig;
      else
        return InvalidInput("PLY format '" + std::string(f) + "' is unknown");
      have_format = true;
    } else if (key == "element") {
      PlyElement e;
      e.name = std::string(line.token());
      int64_t count = 0;
      if (!line.integer(count) || count < 0)
        return InvalidInput("PLY element '" + e.name + "' has no valid count");
      e.count = static_cast<uint64_t>(count);
      h.elements.push_back(std::move(e));
    } else if (key == "property") {
      if (h.elements.empty()) return InvalidInput("PLY property before any element");
      PlyProperty p;
      std::string_view t = line.token();
      if (t == "list") {
        p.is_list = true;
        p.count_type = parse_type(line.token());
        t = line.token();
      }
      p.type = parse_type(t);
      p.name = std::string(line.token());
      if (p.type == PlyType::kInvalid || (p.is_list && p.count_type == PlyType::kInvalid))
        return InvalidInput("PLY property '" + p.name + "' has an unknown type");
      h.elements.back().properties.push_back(std::move(p));
    }
  }
  if (!have_format) return InvalidInput("PLY header has no format line");
  const std::size_t newline = bytes.find('\n', end);
  h.body_offset = newline == std::string_view::npos ? bytes.size() : newline + 1;
  return h;
}

// Reads one value of any PLY type as a double, from text or binary.
class PlyBody {
 public:
  PlyBody(std::string_view body, PlyEncoding enc) : text_(body), bytes_(body), encoding_(enc) {}

  bool read(PlyType type, double& out) {
    if (encoding_ == PlyEncoding::kAscii) return text_.number(out);
    const std::size_t size = type_size(type);
    if (pos_ + size > bytes_.size()) return false;
    unsigned char raw[8];
    std::memcpy(raw, bytes_.data() + pos_, size);
    pos_ += size;
    const bool swap = (encoding_ == PlyEncoding::kBig) == (std::endian::native == std::endian::little);
    if (swap) std::reverse(raw, raw + size);
    out = decode(type, raw);
    return true;
  }
  std::size_t remaining() const {
    return encoding_ == PlyEncoding::kAscii ? text_.remaining() : bytes_.size() - pos_;
  }

 private:
  template <typename T>
  static double as(const unsigned char* raw) {
    T v;
    std::memcpy(&v, raw, sizeof v);
    return static_cast<double>(v);
  }
  static double decode(PlyType type, const unsigned char* raw) {
    switch (type) {
      case PlyType::kInt8:
        return as<int8_t>(raw);
      case PlyType::kUInt8:
        return as<uint8_t>(raw);
      case PlyType::kInt16:
        return as<int16_t>(raw);
      case PlyType::kUInt16:
        return as<uint16_t>(raw);
      case PlyType::kInt32:
        return as<int32_t>(raw);
      case PlyType::kUInt32:
        return as<uint32_t>(raw);
      case PlyType::kFloat32:
        return as<float>(raw);
      default:
        return as<double>(raw);
    }
  }
  TextScanner text_;
  std::string_view bytes_;
  std::size_t pos_ = 0;
  PlyEncoding encoding_;
};

bool is_face_list(const PlyProperty& p) {
  return p.is_list && (p.name == "vertex_indices" || p.name == "vertex_index");
}

// Reads one element instance; fills xyz for vertices and `polygon` for the face list.
Status read_instance(PlyBody& body, const PlyElement& e, Vec3* xyz, std::vector<uint32_t>* polygon,
                     uint64_t vertex_count) {
  for (const PlyProperty& p : e.properties) {
    double value = 0;
    if (!p.is_list) {
      if (!body.read(p.type, value)) return InvalidInput("PLY " + e.name + " data is truncated");
      if (xyz && (p.name == "x" || p.name == "y" || p.name == "z")) (*xyz)[p.name[0] - 'x'] = value;
      continue;
    }
    double count = 0;
    // Written so that a NaN count (a float count type) fails too (found by fuzzing).
    if (!body.read(p.count_type, count) || !(count >= 0 && count <= static_cast<double>(body.remaining())))
      return InvalidInput("PLY " + e.name + " list is truncated or has a bad length");
    const bool wanted = polygon && is_face_list(p);
    if (wanted) polygon->clear();
    for (uint64_t k = 0; k < static_cast<uint64_t>(count); ++k) {
      if (!body.read(p.type, value)) return InvalidInput("PLY " + e.name + " list is truncated");
      if (!wanted) continue;
      if (!(value >= 0 && value < static_cast<double>(vertex_count)))
        return InvalidInput("PLY face refers to vertex " + std::to_string(value) + " of " +
                            std::to_string(vertex_count));
      polygon->push_back(static_cast<uint32_t>(value));
    }
  }
  return Status::Ok();
}

}  // namespace

StatusOr<TriMesh> read_ply(std::string_view bytes, const ReadLimits& limits) {
  MD_ASSIGN_OR_RETURN(const PlyHeader header, parse_header(bytes));
  uint64_t vertex_count = 0;
  for (const PlyElement& e : header.elements) {
    // Every instance takes at least one byte: a count larger than the body is a lie.
    if (e.count > bytes.size())
      return InvalidInput("PLY element '" + e.name + "' declares more items than the file holds");
    if (e.name == "vertex") vertex_count = e.count;
  }
  if (vertex_count > limits.max_vertices)
    return LimitExceeded("PLY declares " + std::to_string(vertex_count) + " vertices; the limit is " +
                         std::to_string(limits.max_vertices));
  PlyBody body(bytes.substr(header.body_offset), header.encoding);
  TriMesh mesh;
  std::vector<uint32_t> polygon;
  for (const PlyElement& e : header.elements) {
    const bool is_vertex = e.name == "vertex";
    const bool is_face = e.name == "face";
    if (is_vertex) mesh.positions.assign(e.count, Vec3::Zero());
    for (uint64_t i = 0; i < e.count; ++i) {
      polygon.clear();
      MD_RETURN_IF_ERROR(read_instance(body, e, is_vertex ? &mesh.positions[i] : nullptr,
                                       is_face ? &polygon : nullptr, vertex_count));
      if (!is_face) continue;
      if (polygon.size() < 3)
        return InvalidInput("PLY face " + std::to_string(i) + " has fewer than 3 vertices");
      if (mesh.triangles.size() + polygon.size() > limits.max_triangles)
        return LimitExceeded("more than " + std::to_string(limits.max_triangles) + " triangles");
      for (std::size_t k = 1; k + 1 < polygon.size(); ++k)
        mesh.triangles.push_back({polygon[0], polygon[k], polygon[k + 1]});
    }
  }
  return mesh;
}

std::string write_ply(const TriMesh& mesh) {
  std::string out = "ply\nformat binary_little_endian 1.0\ncomment meshdenoise\nelement vertex " +
                    std::to_string(mesh.vertex_count()) +
                    "\nproperty double x\nproperty double y\nproperty double z\nelement face " +
                    std::to_string(mesh.face_count()) +
                    "\nproperty list uchar uint vertex_indices\nend_header\n";
  static_assert(std::endian::native == std::endian::little, "binary PLY writer assumes a little-endian host");
  const std::size_t header = out.size();
  out.resize(header + mesh.vertex_count() * 24 + mesh.face_count() * 13);
  char* p = out.data() + header;
  for (const Vec3& v : mesh.positions) {
    std::memcpy(p, v.data(), 24);
    p += 24;
  }
  for (const Triangle& t : mesh.triangles) {
    *p++ = 3;
    std::memcpy(p, t.data(), 12);
    p += 12;
  }
  return out;
}

}  // namespace md
