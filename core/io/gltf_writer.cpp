// glTF 2.0 output: the input scene with each denoised primitive's POSITION replaced, NORMAL
// recomputed, the saliency attributes added and a legend in mesh.extras; optionally every
// denoised primitive compressed with KHR_draco_mesh_compression.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <sstream>

#include "io/draco_codec.h"
#include "io/format_support.h"
#include "io/gltf_model.h"

namespace tinygltf {
std::string base64_encode(unsigned char const* bytes, unsigned int len);  // compiled in gltf_tinygltf.cpp
}

namespace md {

namespace {

constexpr const char* kDraco = "KHR_draco_mesh_compression";

// Appends bufferViews and accessors to buffer 0 of `model`.
class ModelAppender {
 public:
  explicit ModelAppender(tinygltf::Model& model) : model_(model) {
    if (model_.buffers.empty()) model_.buffers.emplace_back();
  }
  int add_view(const void* data, std::size_t size, int stride, int target) {
    std::vector<unsigned char>& buf = model_.buffers[0].data;
    buf.resize((buf.size() + 3) & ~std::size_t{3});  // 4-byte alignment of every view
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = buf.size();
    view.byteLength = size;
    view.byteStride = static_cast<std::size_t>(stride);
    view.target = target;
    buf.insert(buf.end(), static_cast<const unsigned char*>(data),
               static_cast<const unsigned char*>(data) + size);
    model_.bufferViews.push_back(std::move(view));
    return static_cast<int>(model_.bufferViews.size() - 1);
  }
  int add_accessor(int view, std::size_t offset, int component_type, int type, std::size_t count) {
    tinygltf::Accessor a;
    a.bufferView = view;
    a.byteOffset = offset;
    a.componentType = component_type;
    a.type = type;
    a.count = count;
    model_.accessors.push_back(std::move(a));
    return static_cast<int>(model_.accessors.size() - 1);
  }
  tinygltf::Accessor& accessor(int i) { return model_.accessors[i]; }

 private:
  tinygltf::Model& model_;
};

int type_for_components(int components) {
  switch (components) {
    case 1:
      return TINYGLTF_TYPE_SCALAR;
    case 2:
      return TINYGLTF_TYPE_VEC2;
    case 3:
      return TINYGLTF_TYPE_VEC3;
    case 4:
      return TINYGLTF_TYPE_VEC4;
    case 9:
      return TINYGLTF_TYPE_MAT3;
    case 16:
      return TINYGLTF_TYPE_MAT4;
    default:
      return TINYGLTF_TYPE_SCALAR;
  }
}

// Copies name, normalized and min/max of the input accessor a raw attribute came from.
void inherit_accessor(const tinygltf::Model& source, const RawAttribute& raw, tinygltf::Accessor& out) {
  out.type = type_for_components(raw.components);
  if (raw.accessor < 0 || static_cast<std::size_t>(raw.accessor) >= source.accessors.size()) return;
  const tinygltf::Accessor& in = source.accessors[raw.accessor];
  out.type = in.type;
  out.name = in.name;
  out.normalized = in.normalized;
  out.minValues = in.minValues;
  out.maxValues = in.maxValues;
}

void bounds(const std::vector<Vec3>& p, std::vector<double>& lo, std::vector<double>& hi) {
  Eigen::Vector3f mn = Eigen::Vector3f::Constant(INFINITY), mx = Eigen::Vector3f::Constant(-INFINITY);
  for (const Vec3& v : p) {
    mn = mn.cwiseMin(v.cast<float>());
    mx = mx.cwiseMax(v.cast<float>());
  }
  lo = {mn.x(), mn.y(), mn.z()};
  hi = {mx.x(), mx.y(), mx.z()};
}

int write_index_accessor(ModelAppender& out, const std::vector<Triangle>& triangles) {
  const int view = out.add_view(triangles.data(), triangles.size() * sizeof(Triangle), 0,
                                TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  return out.add_accessor(view, 0, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR,
                          3 * triangles.size());
}

// One raw attribute as its own view, elements padded to 4 bytes (glTF vertex alignment rule).
int write_raw_attribute(ModelAppender& out, const tinygltf::Model& source, const RawAttribute& raw) {
  const std::size_t element = component_size(raw.component_type) * raw.components;
  const std::size_t stride = (element + 3) & ~std::size_t{3};
  std::vector<uint8_t> bytes(raw.count * stride, 0);
  for (std::size_t i = 0; i < raw.count; ++i)
    std::memcpy(&bytes[i * stride], &raw.bytes[i * element], element);
  const int view = out.add_view(bytes.data(), bytes.size(), stride != element ? static_cast<int>(stride) : 0,
                                TINYGLTF_TARGET_ARRAY_BUFFER);
  const int acc =
      out.add_accessor(view, 0, raw.component_type, type_for_components(raw.components), raw.count);
  inherit_accessor(source, raw, out.accessor(acc));
  return acc;
}

// POSITION, [NORMAL], _SALIENCY, _FEATURE_CLASS (padded to 4 bytes), _PRINCIPAL_DIR interleaved.
void write_plain_part(ModelAppender& out, const tinygltf::Model& source, const GltfPrimitiveRef& ref,
                      const TriMesh& part, const PartOutput& output, tinygltf::Primitive& prim) {
  const std::size_t n = output.positions.size();
  const std::vector<Vec3> normals = vertex_normals_by_index({output.positions, part.triangles});
  const std::size_t stride = ref.had_normals ? 52 : 40;
  std::vector<uint8_t> block(n * stride, 0);
  const std::vector<uint8_t> classes = feature_class_attribute(output.saliency).bytes;
  auto put3 = [&](std::size_t i, std::size_t at, const Vec3& v) {
    const float f[3] = {static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z())};
    std::memcpy(&block[i * stride + at], f, 12);
  };
  const std::size_t sal_at = ref.had_normals ? 24 : 12;
  for (std::size_t i = 0; i < n; ++i) {
    put3(i, 0, output.positions[i]);
    if (ref.had_normals) put3(i, 12, normals[i]);
    put3(i, sal_at, output.saliency.saliency[i]);
    block[i * stride + sal_at + 12] = classes[i];
    put3(i, sal_at + 16, output.saliency.directions[i]);
  }
  const int view =
      out.add_view(block.data(), block.size(), static_cast<int>(stride), TINYGLTF_TARGET_ARRAY_BUFFER);
  std::map<std::string, int> attributes;
  attributes["POSITION"] = out.add_accessor(view, 0, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, n);
  bounds(output.positions, out.accessor(attributes["POSITION"]).minValues,
         out.accessor(attributes["POSITION"]).maxValues);
  if (ref.had_normals)
    attributes["NORMAL"] = out.add_accessor(view, 12, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, n);
  attributes["_SALIENCY"] =
      out.add_accessor(view, sal_at, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, n);
  attributes["_FEATURE_CLASS"] =
      out.add_accessor(view, sal_at + 12, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_TYPE_SCALAR, n);
  attributes["_PRINCIPAL_DIR"] =
      out.add_accessor(view, sal_at + 16, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, n);
  for (const RawAttribute& raw : ref.attributes)
    if (!is_saliency_semantic(raw.semantic)) attributes[raw.semantic] = write_raw_attribute(out, source, raw);
  if (ref.rewrite_indices) prim.indices = write_index_accessor(out, part.triangles);
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  prim.attributes = std::move(attributes);
  prim.extensions.erase(kDraco);
}

Status write_draco_part(ModelAppender& out, const tinygltf::Model& source, const GltfPrimitiveRef& ref,
                        const TriMesh& part, const PartOutput& output, const WriteOptions& options,
                        tinygltf::Primitive& prim) {
  const DracoPartAttributes inputs(part, ref.attributes, ref.had_normals, output);
  MD_ASSIGN_OR_RETURN(const DracoEncoded enc,
                      encode_draco_primitive(output.positions, part.triangles, inputs.list(), options,
                                             /*decoded_layout=*/true));

  const int view = out.add_view(enc.bytes.data(), enc.bytes.size(), 0, 0);
  std::map<std::string, int> attributes;
  tinygltf::Value::Object ids;
  for (const auto& [semantic, id] : enc.attribute_ids) {
    ids[semantic] = tinygltf::Value(id);
    const int acc =
        out.add_accessor(-1, 0, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, enc.decoded_points);
    for (const DracoInputAttribute& in : inputs.list()) {
      if (in.semantic != semantic || in.raw == nullptr) continue;
      out.accessor(acc).componentType = in.raw->component_type;
      inherit_accessor(source, *in.raw, out.accessor(acc));
      out.accessor(acc).minValues.clear();  // Draco may have changed the values' order, not their range,
      out.accessor(acc).maxValues.clear();  // but quantisation may move them: leave bounds to POSITION
    }
    attributes[semantic] = acc;
  }
  tinygltf::Accessor& pos = out.accessor(attributes["POSITION"]);
  pos.minValues = {enc.position_min.x(), enc.position_min.y(), enc.position_min.z()};
  pos.maxValues = {enc.position_max.x(), enc.position_max.y(), enc.position_max.z()};
  prim.indices = out.add_accessor(-1, 0, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR,
                                  3 * part.face_count());
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  prim.attributes = std::move(attributes);
  tinygltf::Value::Object ext;
  ext["bufferView"] = tinygltf::Value(view);
  ext["attributes"] = tinygltf::Value(ids);
  prim.extensions[kDraco] = tinygltf::Value(ext);
  return Status::Ok();
}

// mesh.extras.meshdenoise: what the added attributes mean.
void add_legend(tinygltf::Mesh& mesh, const WriteOptions& options) {
  if (!mesh.extras.IsObject() && mesh.extras.Type() != tinygltf::NULL_TYPE) return;  // not ours to replace
  tinygltf::Value::Object extras =
      mesh.extras.IsObject() ? mesh.extras.Get<tinygltf::Value::Object>() : tinygltf::Value::Object{};
  tinygltf::Value::Object classes;
  classes["0"] = tinygltf::Value(std::string("surface"));
  classes["1"] = tinygltf::Value(std::string("crease"));
  classes["2"] = tinygltf::Value(std::string("corner"));
  classes["255"] = tinygltf::Value(std::string("none"));
  tinygltf::Value::Object legend;
  legend["_SALIENCY"] = tinygltf::Value(std::string("surface, crease, corner saliency (s1-s2, s2-s3, s3)"));
  legend["_FEATURE_CLASS"] = tinygltf::Value(classes);
  legend["_PRINCIPAL_DIR"] =
      tinygltf::Value(std::string("surface: unit normal; crease: crease direction; else 0"));
  if (!options.legend_method.empty()) legend["method"] = tinygltf::Value(options.legend_method);
  legend["crease_angle_deg"] = tinygltf::Value(options.legend_crease_angle_deg);
  extras["meshdenoise"] = tinygltf::Value(legend);
  mesh.extras = tinygltf::Value(extras);
}

void set_extension_listed(std::vector<std::string>& list, const std::string& name, bool listed) {
  std::erase(list, name);
  if (listed) list.push_back(name);
}

bool embed_image_bytes(const std::string*, const std::string*, const tinygltf::Image* image, bool,
                       std::string* out_uri, void*) {
  if (image->image.empty()) return false;  // keeps the original uri
  *out_uri = "data:" + (image->mimeType.empty() ? std::string("image/png") : image->mimeType) + ";base64," +
             tinygltf::base64_encode(image->image.data(), static_cast<unsigned int>(image->image.size()));
  return true;
}

// tinygltf 2.7 serialises an empty object ({}: a joint node, a default sampler) as null, which
// no loader accepts. Put the empty objects back in the top-level arrays.
// Accessor bounds passed through from the input that cannot be written: tinygltf writes those
// of integer accessors through static_cast<int>, undefined out of int range (found by
// fuzzing), and a bound of 1e400 parses as infinity, which JSON cannot hold. Such bounds are
// invalid glTF anyway and optional outside POSITION (whose bounds we compute): they are dropped.
void drop_unwritable_bounds(tinygltf::Model& model) {
  for (tinygltf::Accessor& a : model.accessors) {
    const bool integer = a.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT;
    auto fits = [&](double v) {
      return std::isfinite(v) && (!integer || (v >= INT32_MIN && v <= INT32_MAX));
    };
    if (!std::all_of(a.minValues.begin(), a.minValues.end(), fits) ||
        !std::all_of(a.maxValues.begin(), a.maxValues.end(), fits)) {
      a.minValues.clear();
      a.maxValues.clear();
    }
  }
}

StatusOr<std::string> restore_empty_objects(std::string bytes, bool binary) {
  MD_ASSIGN_OR_RETURN(const std::string_view text, json_text(bytes, binary));
  nlohmann::json doc = nlohmann::json::parse(text.begin(), text.end(), nullptr, false);
  if (doc.is_discarded()) return Status(StatusCode::kInternal, "tinygltf wrote invalid JSON");
  bool changed = false;
  for (auto& [key, value] : doc.items()) {
    if (!value.is_array()) continue;
    for (nlohmann::json& item : value) {
      if (item.is_null()) {
        item = nlohmann::json::object();
        changed = true;
      }
    }
  }
  if (!changed) return bytes;
  return replace_json(bytes, binary, text, doc);
}

}  // namespace

StatusOr<std::string> write_gltf(const GltfState& state, const std::vector<TriMesh>& parts,
                                 const std::vector<PartOutput>& outputs, const WriteOptions& options) {
  tinygltf::Model model = state.model;
  ModelAppender out(model);
  for (std::size_t i = 0; i < state.refs.size(); ++i) {
    const GltfPrimitiveRef& ref = state.refs[i];
    tinygltf::Primitive& prim = model.meshes[ref.mesh].primitives[ref.primitive];
    if (options.draco) {
      MD_RETURN_IF_ERROR(write_draco_part(out, state.model, ref, parts[i], outputs[i], options, prim));
    } else {
      write_plain_part(out, state.model, ref, parts[i], outputs[i], prim);
    }
    add_legend(model.meshes[ref.mesh], options);
  }
  bool any_draco = false;
  for (const tinygltf::Mesh& m : model.meshes)
    for (const tinygltf::Primitive& p : m.primitives) any_draco = any_draco || p.extensions.count(kDraco);
  set_extension_listed(model.extensionsUsed, kDraco, any_draco);
  set_extension_listed(model.extensionsRequired, kDraco, any_draco);

  drop_unreferenced_data(model);  // the replaced POSITION/NORMAL/index data, unless an extension may hold it
  drop_unwritable_bounds(model);
  const bool binary = options.format == MeshFormat::kGlb;
  if (binary) model.buffers[0].uri.clear();  // buffer 0 becomes the GLB BIN chunk
  tinygltf::TinyGLTF writer;
  writer.SetImageWriter(&embed_image_bytes, nullptr);
  std::ostringstream stream;
  if (!writer.WriteGltfSceneToStream(&model, stream, false, binary))
    return Status(StatusCode::kInternal, "writing the glTF failed");
  return restore_empty_objects(stream.str(), binary);
}

StatusOr<std::string> write_gltf_document(const MeshDocument& doc, const std::vector<PartOutput>& outputs,
                                          const WriteOptions& options) {
  if (const auto* g = dynamic_cast<const GltfState*>(doc.state.get()))
    return write_gltf(*g, doc.parts, outputs, options);
  bool had_normals = false;
  const std::vector<RawAttribute>* attributes = single_part_attributes(doc, had_normals);
  const GltfState state =
      make_single_mesh_state(attributes ? *attributes : std::vector<RawAttribute>{}, had_normals);
  return write_gltf(state, doc.parts, outputs, options);
}

GltfState make_single_mesh_state(std::vector<RawAttribute> attributes, bool had_normals) {
  GltfState state;
  state.model.asset.version = "2.0";
  state.model.asset.generator = "meshdenoise";
  tinygltf::Primitive prim;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  tinygltf::Mesh mesh;
  mesh.primitives.push_back(prim);
  state.model.meshes.push_back(mesh);
  tinygltf::Node node;
  node.mesh = 0;
  state.model.nodes.push_back(node);
  tinygltf::Scene scene;
  scene.nodes.push_back(0);
  state.model.scenes.push_back(scene);
  state.model.defaultScene = 0;
  GltfPrimitiveRef ref;
  ref.mesh = 0;
  ref.primitive = 0;
  ref.had_normals = had_normals;
  ref.rewrite_indices = true;
  ref.attributes = std::move(attributes);
  state.refs.push_back(std::move(ref));
  return state;
}

}  // namespace md
