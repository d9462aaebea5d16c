// glTF 2.0 input: a JSON pre-check of our own (limits, external URIs, required extensions,
// bufferView bounds), then tinygltf with no file system and no image decoding, then the
// triangle primitives extracted with bounds-checked accessor reads.
#include <nlohmann/json.hpp>

#include <cstring>
#include <set>

#include <draco/mesh/mesh.h>

#include "io/draco_codec.h"
#include "io/gltf_model.h"

namespace md {

namespace {

using nlohmann::json;

// Extensions a loader may require that we can honour: we decode the first two and pass the
// others (materials, textures, lights, instancing) through untouched.
const std::set<std::string> kSupportedRequired = {
    "KHR_draco_mesh_compression", "KHR_mesh_quantization",    "KHR_texture_transform",
    "KHR_texture_basisu",         "KHR_materials_unlit",      "KHR_materials_emissive_strength",
    "KHR_materials_ior",          "KHR_materials_specular",   "KHR_materials_transmission",
    "KHR_materials_volume",       "KHR_materials_clearcoat",  "KHR_materials_sheen",
    "KHR_materials_iridescence",  "KHR_materials_anisotropy", "KHR_materials_variants",
    "KHR_lights_punctual",        "EXT_texture_webp",         "EXT_mesh_gpu_instancing"};

}  // namespace

// The JSON of a .glb (first chunk), or the whole text of a .gltf.
StatusOr<std::string_view> json_text(std::string_view bytes, bool binary) {
  if (!binary) return bytes;
  auto u32 = [&](std::size_t at) {
    uint32_t v;
    std::memcpy(&v, bytes.data() + at, 4);
    return v;
  };
  if (bytes.size() < 20 || bytes.substr(0, 4) != "glTF")
    return InvalidInput("not a GLB file: the magic 'glTF' is missing");
  if (u32(4) != 2) return Unsupported("GLB version " + std::to_string(u32(4)) + " is not glTF 2.0");
  const uint32_t chunk = u32(12);
  if (u32(16) != 0x4E4F534Au) return InvalidInput("GLB: the first chunk is not JSON");
  if (chunk > bytes.size() - 20) return InvalidInput("GLB: the JSON chunk is longer than the file");
  return bytes.substr(20, chunk);
}

namespace {

Status check_uris(const json& doc, const char* array) {
  if (!doc.contains(array) || !doc[array].is_array()) return Status::Ok();
  for (const json& item : doc[array]) {
    if (!item.is_object() || !item.contains("uri")) continue;
    if (!item["uri"].is_string()) return InvalidInput(std::string(array) + ": uri must be a string");
    const std::string& uri = item["uri"].get_ref<const std::string&>();
    if (uri.rfind("data:", 0) != 0)
      return Unsupported(
          std::string(array) + " uri '" + uri.substr(0, 80) +
          "' is an external file; meshdenoise reads only the uploaded bytes: embed it (data: URI) or send a .glb");
  }
  return Status::Ok();
}

Status check_buffer_views(const json& doc) {
  if (!doc.contains("bufferViews")) return Status::Ok();
  const json& views = doc["bufferViews"];
  const json empty = json::array();
  const json& buffers = doc.contains("buffers") ? doc["buffers"] : empty;
  if (!views.is_array() || !buffers.is_array()) return InvalidInput("bufferViews and buffers must be arrays");
  for (std::size_t i = 0; i < views.size(); ++i) {
    const json& v = views[i];
    const auto num = [&](const json& o, const char* key) -> double {
      return o.is_object() && o.contains(key) && o[key].is_number() ? o[key].get<double>() : -1.0;
    };
    const double b = num(v, "buffer"), length = num(v, "byteLength");
    const double offset = v.is_object() && v.contains("byteOffset") ? num(v, "byteOffset") : 0.0;
    if (b < 0 || b >= static_cast<double>(buffers.size()) || length < 0 || offset < 0)
      return InvalidInput("bufferView " + std::to_string(i) +
                          " has a missing or invalid buffer, byteOffset or byteLength");
    const double buffer_length = num(buffers[static_cast<std::size_t>(b)], "byteLength");
    if (offset + length > buffer_length)
      return InvalidInput("bufferView " + std::to_string(i) + " lies outside buffer " +
                          std::to_string(static_cast<int>(b)));
  }
  return Status::Ok();
}

Status precheck_json(std::string_view text, const ReadLimits& limits, json& doc) {
  if (text.size() > limits.max_json_bytes)
    return LimitExceeded("the glTF JSON is " + std::to_string(text.size()) + " bytes; the limit is " +
                         std::to_string(limits.max_json_bytes));
  bool too_deep = false;
  const json::parser_callback_t depth_guard = [&](int depth, json::parse_event_t, json&) {
    if (depth > limits.max_json_depth) too_deep = true;
    return !too_deep;
  };
  doc = json::parse(text.begin(), text.end(), depth_guard, /*allow_exceptions=*/false);
  if (too_deep)
    return LimitExceeded("the glTF JSON nests deeper than " + std::to_string(limits.max_json_depth) +
                         " levels");
  if (doc.is_discarded() || !doc.is_object()) return InvalidInput("the glTF JSON is not a valid JSON object");
  if (doc.contains("extensionsRequired") && doc["extensionsRequired"].is_array()) {
    for (const json& e : doc["extensionsRequired"]) {
      if (!e.is_string() || !kSupportedRequired.count(e.get<std::string>()))
        return Unsupported("the file requires glTF extension " + e.dump() +
                           ", which meshdenoise does not support");
    }
  }
  MD_RETURN_IF_ERROR(check_uris(doc, "buffers"));
  MD_RETURN_IF_ERROR(check_uris(doc, "images"));
  return check_buffer_views(doc);
}

// tinygltf built without Draco refuses an indices accessor without bufferView, which is what a
// Draco primitive has. Draco gives us the faces, so such "indices" are dropped before loading.
bool strip_draco_indices(json& doc) {
  bool changed = false;
  if (!doc.contains("meshes") || !doc["meshes"].is_array()) return false;
  for (json& mesh : doc["meshes"]) {
    if (!mesh.is_object() || !mesh.contains("primitives") || !mesh["primitives"].is_array()) continue;
    for (json& prim : mesh["primitives"]) {
      if (prim.is_object() && prim.contains("indices") && prim.contains("extensions") &&
          prim["extensions"].is_object() && prim["extensions"].contains("KHR_draco_mesh_compression")) {
        prim.erase("indices");
        changed = true;
      }
    }
  }
  return changed;
}

}  // namespace

std::string replace_json(std::string_view bytes, bool binary, std::string_view old_json,
                         const nlohmann::json& doc) {
  std::string text = doc.dump();
  if (!binary) return text;
  while (text.size() % 4 != 0) text += ' ';
  const std::size_t rest_at = 20 + old_json.size();
  const std::string_view rest = bytes.substr(std::min(rest_at, bytes.size()));
  std::string out(bytes.substr(0, 12));
  const uint32_t total = static_cast<uint32_t>(20 + text.size() + rest.size());
  const uint32_t chunk = static_cast<uint32_t>(text.size());
  std::memcpy(&out[8], &total, 4);
  out.append(reinterpret_cast<const char*>(&chunk), 4);
  out.append(bytes.substr(16, 4));
  out += text;
  out.append(rest);
  return out;
}

namespace {

// File system callbacks that refuse everything: nothing outside the upload is ever read.
bool deny_exists(const std::string&, void*) { return false; }
std::string keep_path(const std::string& p, void*) { return p; }
bool deny_read(std::vector<unsigned char>*, std::string* err, const std::string&, void*) {
  if (err) *err += "external files are not read";
  return false;
}
bool deny_write(std::string*, const std::string&, const std::vector<unsigned char>&, void*) { return false; }

// Keeps the encoded bytes of data-URI images (to write them back) and never decodes them.
bool keep_image_bytes(tinygltf::Image* image, const int, std::string*, std::string*, int, int,
                      const unsigned char* bytes, int size, void*) {
  if (image->bufferView < 0 && size > 0) image->image.assign(bytes, bytes + size);
  return true;
}

// glTF primitive modes to a triangle list (spec §3.7.2.1 for strips and fans).
StatusOr<std::vector<Triangle>> assemble_triangles(int mode, const std::vector<uint32_t>& idx) {
  std::vector<Triangle> tris;
  if (mode == TINYGLTF_MODE_TRIANGLES) {
    tris.reserve(idx.size() / 3);
    for (std::size_t i = 0; i + 2 < idx.size(); i += 3) tris.push_back({idx[i], idx[i + 1], idx[i + 2]});
  } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
    for (std::size_t i = 0; i + 2 < idx.size(); ++i)
      tris.push_back(i % 2 == 0 ? Triangle{idx[i], idx[i + 1], idx[i + 2]}
                                : Triangle{idx[i + 1], idx[i], idx[i + 2]});
  } else {
    for (std::size_t i = 1; i + 1 < idx.size(); ++i) tris.push_back({idx[i], idx[i + 1], idx[0]});
  }
  return tris;
}

Status extract_plain_primitive(const tinygltf::Model& model, const tinygltf::Primitive& prim,
                               const ReadLimits& limits, TriMesh& mesh, GltfPrimitiveRef& ref) {
  const auto pos = prim.attributes.find("POSITION");
  if (pos == prim.attributes.end()) return InvalidInput("a triangle primitive has no POSITION attribute");
  MD_ASSIGN_OR_RETURN(mesh.positions, read_positions(model, pos->second, limits));
  const std::size_t n = mesh.positions.size();
  for (const auto& [semantic, accessor] : prim.attributes) {
    if (semantic == "POSITION") continue;
    if (semantic == "NORMAL") {
      ref.had_normals = true;
      continue;
    }
    MD_ASSIGN_OR_RETURN(RawAttribute raw, read_raw_attribute(model, semantic, accessor, limits));
    if (raw.count != n) return InvalidInput("attribute " + semantic + " has a different count than POSITION");
    ref.attributes.push_back(std::move(raw));
  }
  std::vector<uint32_t> indices;
  ref.indexed = prim.indices >= 0;
  if (ref.indexed) {
    MD_ASSIGN_OR_RETURN(indices, read_indices(model, prim.indices, n, limits));
  } else {
    indices.resize(n);
    for (std::size_t i = 0; i < n; ++i) indices[i] = static_cast<uint32_t>(i);
  }
  const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
  MD_ASSIGN_OR_RETURN(mesh.triangles, assemble_triangles(mode, indices));
  ref.rewrite_indices = mode != TINYGLTF_MODE_TRIANGLES;
  if (ref.rewrite_indices) ref.indexed = true;
  return Status::Ok();
}

}  // namespace

StatusOr<DracoPrimitive> decode_draco_primitive(const tinygltf::Model& model, const tinygltf::Primitive& prim,
                                                const ReadLimits& limits) {
  const tinygltf::Value& ext = prim.extensions.at("KHR_draco_mesh_compression");
  const tinygltf::Value& view_value = ext.Get("bufferView");
  const tinygltf::Value& attributes = ext.Get("attributes");
  if (!view_value.IsInt() || !attributes.IsObject())
    return InvalidInput("KHR_draco_mesh_compression needs an integer bufferView and an attributes object");
  const int view_index = view_value.GetNumberAsInt();
  if (view_index < 0 || static_cast<std::size_t>(view_index) >= model.bufferViews.size())
    return InvalidInput("KHR_draco_mesh_compression refers to bufferView " + std::to_string(view_index) +
                        ", which does not exist");
  const tinygltf::BufferView& view = model.bufferViews[view_index];
  if (view.buffer < 0 || static_cast<std::size_t>(view.buffer) >= model.buffers.size() ||
      view.byteOffset > model.buffers[view.buffer].data.size() ||
      view.byteLength > model.buffers[view.buffer].data.size() - view.byteOffset)
    return InvalidInput("the Draco bufferView lies outside its buffer");
  const char* start = reinterpret_cast<const char*>(model.buffers[view.buffer].data.data()) + view.byteOffset;
  MD_ASSIGN_OR_RETURN(const std::unique_ptr<draco::Mesh> dmesh,
                      decode_draco_mesh({start, view.byteLength}, limits));
  DracoPrimitive out;
  MD_ASSIGN_OR_RETURN(out.mesh, draco_positions_and_faces(*dmesh));
  for (const std::string& semantic : attributes.Keys()) {
    if (semantic == "POSITION") continue;
    if (semantic == "NORMAL") {
      out.had_normals = true;
      continue;
    }
    const tinygltf::Value& id = attributes.Get(semantic);
    const auto acc = prim.attributes.find(semantic);
    if (!id.IsInt() || acc == prim.attributes.end() || acc->second < 0 ||
        static_cast<std::size_t>(acc->second) >= model.accessors.size())
      return InvalidInput("Draco attribute " + semantic + " has no matching accessor");
    const draco::PointAttribute* att =
        dmesh->GetAttributeByUniqueId(static_cast<uint32_t>(id.GetNumberAsInt()));
    if (att == nullptr) return InvalidInput("Draco attribute " + semantic + " is not in the Draco stream");
    const tinygltf::Accessor& a = model.accessors[acc->second];
    MD_ASSIGN_OR_RETURN(RawAttribute raw,
                        raw_from_draco(*att, out.mesh.vertex_count(), semantic, a.componentType,
                                       tinygltf::GetNumComponentsInType(a.type)));
    raw.accessor = acc->second;
    out.attributes.push_back(std::move(raw));
  }
  return out;
}

StatusOr<MeshDocument> read_gltf(std::string_view bytes, bool binary, const ReadLimits& limits) {
  MD_ASSIGN_OR_RETURN(const std::string_view text, json_text(bytes, binary));
  json parsed;
  MD_RETURN_IF_ERROR(precheck_json(text, limits, parsed));
  std::string rewritten;
  if (strip_draco_indices(parsed)) {
    rewritten = replace_json(bytes, binary, text, parsed);
    bytes = rewritten;
  }
  auto state = std::make_shared<GltfState>();
  tinygltf::TinyGLTF loader;
  loader.SetFsCallbacks({&deny_exists, &keep_path, &deny_read, &deny_write, nullptr});
  loader.SetImageLoader(&keep_image_bytes, nullptr);
  std::string err, warn;
  const bool ok = binary ? loader.LoadBinaryFromMemory(&state->model, &err, &warn,
                                                       reinterpret_cast<const unsigned char*>(bytes.data()),
                                                       static_cast<unsigned int>(bytes.size()), "")
                         : loader.LoadASCIIFromString(&state->model, &err, &warn, bytes.data(),
                                                      static_cast<unsigned int>(bytes.size()), "");
  if (!ok) return InvalidInput("invalid glTF: " + err.substr(0, 400));

  MeshDocument doc;
  doc.format = binary ? MeshFormat::kGlb : MeshFormat::kGltf;
  std::size_t total_triangles = 0;
  for (std::size_t m = 0; m < state->model.meshes.size(); ++m) {
    const std::vector<tinygltf::Primitive>& prims = state->model.meshes[m].primitives;
    for (std::size_t p = 0; p < prims.size(); ++p) {
      const tinygltf::Primitive& prim = prims[p];
      const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
      if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
          mode != TINYGLTF_MODE_TRIANGLE_FAN) {
        ++doc.skipped_primitives;  // points and lines pass through untouched
        continue;
      }
      GltfPrimitiveRef ref;
      ref.mesh = static_cast<int>(m);
      ref.primitive = static_cast<int>(p);
      TriMesh mesh;
      if (prim.extensions.count("KHR_draco_mesh_compression")) {
        MD_ASSIGN_OR_RETURN(DracoPrimitive decoded, decode_draco_primitive(state->model, prim, limits));
        mesh = std::move(decoded.mesh);
        ref.attributes = std::move(decoded.attributes);
        ref.had_normals = decoded.had_normals;
        ref.rewrite_indices = true;
      } else {
        MD_RETURN_IF_ERROR(extract_plain_primitive(state->model, prim, limits, mesh, ref));
      }
      total_triangles += mesh.face_count();
      if (total_triangles > limits.max_triangles)
        return LimitExceeded("the file has more than " + std::to_string(limits.max_triangles) + " triangles");
      doc.parts.push_back(std::move(mesh));
      state->refs.push_back(std::move(ref));
    }
  }
  doc.state = std::move(state);
  return doc;
}

}  // namespace md
