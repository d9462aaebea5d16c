#include "io/draco_codec.h"
#include "io/draco_header.h"

#include <draco/compression/decode.h>
#include <draco/compression/encode.h>
#include <draco/mesh/mesh.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <limits>

namespace md {

StatusOr<std::unique_ptr<draco::Mesh>> decode_draco_mesh(std::string_view bytes, const ReadLimits& limits) {
  draco::DecoderBuffer buffer;
  buffer.Init(bytes.data(), bytes.size());
  auto type = draco::Decoder::GetEncodedGeometryType(&buffer);
  if (!type.ok()) return InvalidInput("not a Draco stream: " + type.status().error_msg_string());
  if (type.value() == draco::POINT_CLOUD)
    return Unprocessable("the Draco stream is a point cloud; meshdenoise needs a triangle mesh");
  if (type.value() != draco::TRIANGULAR_MESH) return InvalidInput("the Draco stream holds no triangle mesh");
  MD_RETURN_IF_ERROR(check_draco_declared(bytes, limits));  // before Draco allocates for them
  draco::Decoder decoder;
  auto decoded = decoder.DecodeMeshFromBuffer(&buffer);
  if (!decoded.ok())
    return InvalidInput("the Draco stream could not be decoded: " + decoded.status().error_msg_string());
  std::unique_ptr<draco::Mesh> mesh = std::move(decoded).value();
  if (mesh->num_points() > limits.max_vertices)
    return LimitExceeded("the Draco mesh has " + std::to_string(mesh->num_points()) +
                         " vertices; the limit is " + std::to_string(limits.max_vertices));
  if (mesh->num_faces() > limits.max_triangles)
    return LimitExceeded("the Draco mesh has " + std::to_string(mesh->num_faces()) +
                         " triangles; the limit is " + std::to_string(limits.max_triangles));
  return mesh;
}

StatusOr<TriMesh> draco_positions_and_faces(const draco::Mesh& mesh) {
  const draco::PointAttribute* pos = mesh.GetNamedAttribute(draco::GeometryAttribute::POSITION);
  if (pos == nullptr || pos->num_components() != 3)
    return InvalidInput("the Draco mesh has no 3-component POSITION");
  if (pos->data_type() == draco::DT_BOOL ||
      pos->data_type() == draco::DT_INVALID)  // Draco would load them as bool
    return InvalidInput("the Draco POSITION attribute is not numeric");
  TriMesh out;
  out.positions.resize(mesh.num_points());
  for (uint32_t i = 0; i < mesh.num_points(); ++i) {
    float p[3];
    if (!pos->ConvertValue<float>(pos->mapped_index(draco::PointIndex(i)), 3, p))
      return InvalidInput("the Draco POSITION attribute could not be read");
    out.positions[i] = Vec3(p[0], p[1], p[2]);
  }
  out.triangles.resize(mesh.num_faces());
  for (uint32_t f = 0; f < mesh.num_faces(); ++f) {
    const draco::Mesh::Face& face = mesh.face(draco::FaceIndex(f));
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = face[k].value();
      if (v >= mesh.num_points()) return InvalidInput("a Draco face refers to a point that does not exist");
      out.triangles[f][k] = v;
    }
  }
  return out;
}

namespace {

template <typename T>
bool convert_all(const draco::PointAttribute& att, std::size_t points, int components, uint8_t* out) {
  T values[16];
  for (std::size_t i = 0; i < points; ++i) {
    if (!att.ConvertValue<T>(att.mapped_index(draco::PointIndex(static_cast<uint32_t>(i))),
                             static_cast<int8_t>(components), values))
      return false;
    std::memcpy(out + i * components * sizeof(T), values, components * sizeof(T));
  }
  return true;
}

// DT_BOOL values read as bytes (nonzero = 1): Draco's own conversion loads them as C++ bool,
// undefined for a stored byte other than 0 or 1 (found by fuzzing).
bool copy_bools(const draco::PointAttribute& att, std::size_t points, int components, uint8_t* out) {
  for (std::size_t i = 0; i < points; ++i) {
    const uint8_t* value = att.GetAddress(att.mapped_index(draco::PointIndex(static_cast<uint32_t>(i))));
    if (!att.IsAddressValid(value) || !att.IsAddressValid(value + components - 1)) return false;
    for (int k = 0; k < components; ++k) out[i * components + k] = value[k] != 0;
  }
  return true;
}

}  // namespace

StatusOr<RawAttribute> raw_from_draco(const draco::PointAttribute& att, std::size_t points,
                                      const std::string& semantic, int component_type, int components) {
  if (components < 1 || components > 16 || att.num_components() != components)
    return InvalidInput("Draco attribute " + semantic + " has " + std::to_string(att.num_components()) +
                        " components where " + std::to_string(components) + " are declared");
  RawAttribute raw;
  raw.semantic = semantic;
  raw.component_type = component_type;
  raw.components = components;
  raw.count = points;
  raw.bytes.resize(points * components * component_size(component_type));
  bool ok = false;
  if (att.data_type() == draco::DT_BOOL) {
    if (component_type != kUnsignedByte) return InvalidInput("Draco attribute " + semantic + " is boolean");
    ok = copy_bools(att, points, components, raw.bytes.data());
  } else {
    switch (component_type) {
      case kByte:
        ok = convert_all<int8_t>(att, points, components, raw.bytes.data());
        break;
      case kUnsignedByte:
        ok = convert_all<uint8_t>(att, points, components, raw.bytes.data());
        break;
      case kShort:
        ok = convert_all<int16_t>(att, points, components, raw.bytes.data());
        break;
      case kUnsignedShort:
        ok = convert_all<uint16_t>(att, points, components, raw.bytes.data());
        break;
      case kUnsignedInt:
        ok = convert_all<uint32_t>(att, points, components, raw.bytes.data());
        break;
      case kFloat:
        ok = convert_all<float>(att, points, components, raw.bytes.data());
        break;
      default:
        return InvalidInput("attribute " + semantic + " has an unsupported component type");
    }
  }
  if (!ok) return InvalidInput("Draco attribute " + semantic + " could not be converted");
  return raw;
}

namespace {

draco::DataType draco_type(int component_type) {
  switch (component_type) {
    case kByte:
      return draco::DT_INT8;
    case kUnsignedByte:
      return draco::DT_UINT8;
    case kShort:
      return draco::DT_INT16;
    case kUnsignedShort:
      return draco::DT_UINT16;
    case kUnsignedInt:
      return draco::DT_UINT32;
    default:
      return draco::DT_FLOAT32;
  }
}

draco::GeometryAttribute::Type draco_semantic(const std::string& s) {
  if (s == "POSITION") return draco::GeometryAttribute::POSITION;
  if (s == "NORMAL") return draco::GeometryAttribute::NORMAL;
  if (s.rfind("TEXCOORD_", 0) == 0) return draco::GeometryAttribute::TEX_COORD;
  if (s.rfind("COLOR_", 0) == 0) return draco::GeometryAttribute::COLOR;
  return draco::GeometryAttribute::GENERIC;
}

// Adds one attribute with identity point mapping; GENERIC ones carry metadata name = semantic.
int add_attribute(draco::Mesh& mesh, const std::string& semantic, int component_type, int components,
                  const uint8_t* bytes) {
  const draco::DataType dt = draco_type(component_type);
  const std::size_t element = component_size(component_type) * components;
  draco::GeometryAttribute ga;
  ga.Init(draco_semantic(semantic), nullptr, static_cast<uint8_t>(components), dt, false,
          static_cast<int64_t>(element), 0);
  const int id = mesh.AddAttribute(ga, true, mesh.num_points());
  draco::PointAttribute* att = mesh.attribute(id);
  for (uint32_t i = 0; i < mesh.num_points(); ++i)
    att->SetAttributeValue(draco::AttributeValueIndex(i), bytes + i * element);
  if (ga.attribute_type() == draco::GeometryAttribute::GENERIC) {
    auto metadata = std::make_unique<draco::AttributeMetadata>();
    metadata->AddEntryString("name", semantic);
    mesh.AddAttributeMetadata(id, std::move(metadata));
  }
  return id;
}

}  // namespace

namespace {

// Draco's integer attribute encoder sizes an entropy histogram by the range of the values (a
// range of 1.3e9 made it allocate 1.7 GB, one of 4e9 made it fail: found by fuzzing), so
// integer attributes passed through to Draco output may span at most 2^20 (and stay below 2^31).
constexpr int64_t kMaxDracoIntegerRange = int64_t{1} << 20;

// The span of the values, and (in `largest`) the largest of them.
template <typename T>
int64_t value_range(const std::vector<uint8_t>& bytes, int64_t& largest) {
  int64_t lo = INT64_MAX, hi = INT64_MIN;
  for (std::size_t at = 0; at + sizeof(T) <= bytes.size(); at += sizeof(T)) {
    T v;
    std::memcpy(&v, bytes.data() + at, sizeof(T));
    lo = std::min<int64_t>(lo, v), hi = std::max<int64_t>(hi, v);
  }
  largest = hi;
  return hi >= lo ? hi - lo : 0;
}

Status check_integer_range(const RawAttribute& raw) {
  int64_t range = 0, largest = 0;
  switch (raw.component_type) {
    case kShort:
      range = value_range<int16_t>(raw.bytes, largest);
      break;
    case kUnsignedShort:
      range = value_range<uint16_t>(raw.bytes, largest);
      break;
    case kUnsignedInt:
      range = value_range<uint32_t>(raw.bytes, largest);
      break;
    default:
      return Status::Ok();  // bytes span at most 255; floats are not entropy-coded by range
  }
  if (largest > INT32_MAX)  // Draco's integer coder works in int32: its encode fails (fuzzing)
    return Unprocessable("attribute " + raw.semantic +
                         " holds integers above 2^31 - 1, which Draco output cannot store; "
                         "ask for glTF output without Draco");
  if (range <= kMaxDracoIntegerRange) return Status::Ok();
  return Unprocessable(
      "attribute " + raw.semantic + " holds integers spanning " + std::to_string(range) +
      " (more than 2^20), which Draco output cannot store; ask for glTF output without Draco");
}

}  // namespace

DracoPartAttributes::DracoPartAttributes(const TriMesh& part, const std::vector<RawAttribute>& kept,
                                         bool with_normals, const PartOutput& output)
    : classes_(feature_class_attribute(output.saliency)) {
  if (with_normals) {
    normals_ = vertex_normals_by_index({output.positions, part.triangles});
    list_.push_back({"NORMAL", nullptr, &normals_});
  }
  for (const RawAttribute& raw : kept)
    if (!is_saliency_semantic(raw.semantic)) list_.push_back({raw.semantic, &raw, nullptr});
  list_.push_back({"_SALIENCY", nullptr, &output.saliency.saliency});
  list_.push_back({"_FEATURE_CLASS", &classes_, nullptr});
  list_.push_back({"_PRINCIPAL_DIR", nullptr, &output.saliency.directions});
}

StatusOr<DracoEncoded> encode_draco_primitive(const std::vector<Vec3>& positions,
                                              const std::vector<Triangle>& triangles,
                                              const std::vector<DracoInputAttribute>& attributes,
                                              const WriteOptions& options, bool decoded_layout) {
  draco::Mesh mesh;
  mesh.set_num_points(static_cast<uint32_t>(positions.size()));
  mesh.SetNumFaces(triangles.size());
  for (std::size_t f = 0; f < triangles.size(); ++f) {
    const Triangle& t = triangles[f];
    mesh.SetFace(draco::FaceIndex(static_cast<uint32_t>(f)),
                 {draco::PointIndex(t[0]), draco::PointIndex(t[1]), draco::PointIndex(t[2])});
  }
  DracoEncoded out;
  auto add_vec3 = [&](const std::string& semantic, const std::vector<Vec3>& values) {
    std::vector<float> floats(values.size() * 3);
    for (std::size_t i = 0; i < values.size(); ++i)
      for (int k = 0; k < 3; ++k) floats[3 * i + k] = static_cast<float>(values[i][k]);
    const int id = add_attribute(mesh, semantic, kFloat, 3, reinterpret_cast<uint8_t*>(floats.data()));
    out.attribute_ids.emplace_back(semantic, mesh.attribute(id)->unique_id());
  };
  add_vec3("POSITION", positions);
  for (const DracoInputAttribute& a : attributes) {
    if (a.vec3 != nullptr) {
      add_vec3(a.semantic, *a.vec3);
    } else {
      MD_RETURN_IF_ERROR(check_integer_range(*a.raw));
      const int id =
          add_attribute(mesh, a.semantic, a.raw->component_type, a.raw->components, a.raw->bytes.data());
      out.attribute_ids.emplace_back(a.semantic, mesh.attribute(id)->unique_id());
    }
  }
  // Draco quantises positions over their bounding box in float: a box wider than the float
  // range makes its quantiser produce garbage symbols and its entropy coder crash (found by
  // fuzzing), so such a mesh is refused rather than encoded.
  Vec3 lo = positions.empty() ? Vec3::Zero() : positions[0], hi = lo;
  for (const Vec3& p : positions) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  if (options.draco_position_bits > 0 && !((hi - lo).cast<float>().allFinite()))
    return Unprocessable(
        "the mesh is wider than the 32-bit float range along an axis; Draco cannot quantise it");
  draco::Encoder encoder;
  if (options.draco_position_bits > 0)
    encoder.SetAttributeQuantization(draco::GeometryAttribute::POSITION, options.draco_position_bits);
  const int speed = 10 - std::clamp(options.draco_compression_level, 0, 10);
  encoder.SetSpeedOptions(speed, speed);
  draco::EncoderBuffer buffer;
  const draco::Status status = encoder.EncodeMeshToBuffer(mesh, &buffer);
  if (!status.ok())
    return Status(StatusCode::kInternal, "Draco encoding failed: " + status.error_msg_string());
  out.bytes.assign(buffer.data(), buffer.size());
  if (!decoded_layout) return out;

  // The glTF accessors must describe the decoded data: decode once to learn its count and bounds.
  ReadLimits unlimited;
  unlimited.max_vertices = unlimited.max_triangles = std::numeric_limits<std::size_t>::max();
  unlimited.max_draco_elements_per_byte = 0;  // our own stream
  MD_ASSIGN_OR_RETURN(const std::unique_ptr<draco::Mesh> decoded, decode_draco_mesh(out.bytes, unlimited));
  MD_ASSIGN_OR_RETURN(const TriMesh check, draco_positions_and_faces(*decoded));
  out.decoded_points = check.vertex_count();
  out.position_min = out.position_max = check.positions.empty() ? Vec3::Zero() : check.positions[0];
  for (const Vec3& p : check.positions) {
    out.position_min = out.position_min.cwiseMin(p);
    out.position_max = out.position_max.cwiseMax(p);
  }
  return out;
}

}  // namespace md
