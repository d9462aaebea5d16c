// Dropping what the written model no longer refers to: the input's POSITION/NORMAL (and, for
// Draco or strip input, index) data that the writer replaced would otherwise stay in the
// buffer as dead bytes (a 3.7M-triangle scan: 118 MB in, 192 MB out).
#include <algorithm>
#include <cstring>
#include <string>
#include <vector>

#include "io/gltf_model.h"

namespace md {

namespace {

constexpr const char* kDraco = "KHR_draco_mesh_compression";

// Extensions known to hold no accessor or bufferView index, or (Draco) one we follow. Anything
// else might refer to an accessor or view by an index we would not renumber.
bool holds_no_hidden_reference(const std::string& name) {
  static const char* const kKnown[] = {kDraco, "KHR_mesh_quantization", "KHR_lights_punctual",
                                       "KHR_materials_variants", "KHR_xmp_json_ld", "KHR_texture_transform",
                                       "KHR_texture_basisu", "EXT_texture_webp", "EXT_texture_avif"};
  for (const char* known : kKnown)
    if (name == known) return true;
  return name.rfind("KHR_materials_", 0) == 0;  // material parameters: textures, not accessors
}

bool extensions_are_known(const tinygltf::ExtensionMap& extensions) {
  for (const auto& entry : extensions)
    if (!holds_no_hidden_reference(entry.first)) return false;
  return true;
}

template <typename Objects>
bool all_extensions_known(const Objects& objects) {
  for (const auto& object : objects)
    if (!extensions_are_known(object.extensions)) return false;
  return true;
}

bool only_known_extensions(const tinygltf::Model& model) {
  for (const std::string& name : model.extensionsUsed)
    if (!holds_no_hidden_reference(name)) return false;
  if (!extensions_are_known(model.extensions)) return false;
  for (const tinygltf::Mesh& mesh : model.meshes)
    if (!extensions_are_known(mesh.extensions) || !all_extensions_known(mesh.primitives)) return false;
  return all_extensions_known(model.nodes) && all_extensions_known(model.accessors) &&
         all_extensions_known(model.bufferViews) && all_extensions_known(model.buffers) &&
         all_extensions_known(model.images) && all_extensions_known(model.skins) &&
         all_extensions_known(model.animations);
}

// Old index -> new index (-1: dropped), keeping the order of what stays.
std::vector<int> renumbering(const std::vector<bool>& used) {
  std::vector<int> map(used.size(), -1);
  int next = 0;
  for (std::size_t i = 0; i < used.size(); ++i)
    if (used[i]) map[i] = next++;
  return map;
}

// Calls f(index&) for every accessor reference in the model.
template <typename F>
void for_each_accessor_ref(tinygltf::Model& model, F&& f) {
  for (tinygltf::Mesh& mesh : model.meshes) {
    for (tinygltf::Primitive& prim : mesh.primitives) {
      for (auto& entry : prim.attributes) f(entry.second);
      f(prim.indices);
      for (auto& target : prim.targets)
        for (auto& entry : target) f(entry.second);
    }
  }
  for (tinygltf::Skin& skin : model.skins) f(skin.inverseBindMatrices);
  for (tinygltf::Animation& animation : model.animations) {
    for (tinygltf::AnimationSampler& sampler : animation.samplers) {
      f(sampler.input);
      f(sampler.output);
    }
  }
}

// The bufferView of a primitive's KHR_draco_mesh_compression, or -1.
int draco_view(const tinygltf::Primitive& prim) {
  const auto it = prim.extensions.find(kDraco);
  if (it == prim.extensions.end() || !it->second.Has("bufferView")) return -1;
  const tinygltf::Value& view = it->second.Get("bufferView");
  return view.IsInt() ? view.Get<int>() : -1;
}

void set_draco_view(tinygltf::Primitive& prim, int view) {
  tinygltf::Value::Object ext = prim.extensions[kDraco].Get<tinygltf::Value::Object>();
  ext["bufferView"] = tinygltf::Value(view);
  prim.extensions[kDraco] = tinygltf::Value(ext);
}

// Calls f(index&) for every bufferView reference of the (kept) accessors, images and Draco
// primitives; Draco's index is copied out and written back.
template <typename F>
void for_each_view_ref(tinygltf::Model& model, F&& f) {
  for (tinygltf::Accessor& a : model.accessors) {
    f(a.bufferView);
    if (a.sparse.isSparse) {
      f(a.sparse.indices.bufferView);
      f(a.sparse.values.bufferView);
    }
  }
  for (tinygltf::Image& image : model.images) f(image.bufferView);
  for (tinygltf::Mesh& mesh : model.meshes) {
    for (tinygltf::Primitive& prim : mesh.primitives) {
      int view = draco_view(prim);
      if (view < 0) continue;
      f(view);
      set_draco_view(prim, view);
    }
  }
}

bool in_range(int index, std::size_t size) { return index >= 0 && static_cast<std::size_t>(index) < size; }

// Drops unreferenced accessors; returns which bufferViews the kept ones, images and Draco use.
std::vector<bool> drop_unused_accessors(tinygltf::Model& model) {
  std::vector<bool> used_accessors(model.accessors.size(), false);
  for_each_accessor_ref(model, [&](int& a) {
    if (in_range(a, used_accessors.size())) used_accessors[a] = true;
  });
  const std::vector<int> accessor_map = renumbering(used_accessors);
  std::vector<tinygltf::Accessor> kept;
  for (std::size_t i = 0; i < model.accessors.size(); ++i)
    if (used_accessors[i]) kept.push_back(std::move(model.accessors[i]));
  model.accessors = std::move(kept);
  for_each_accessor_ref(model, [&](int& a) {
    if (in_range(a, accessor_map.size())) a = accessor_map[a];
  });
  std::vector<bool> used_views(model.bufferViews.size(), false);
  for_each_view_ref(model, [&](int& v) {
    if (in_range(v, used_views.size())) used_views[v] = true;
  });
  return used_views;
}

// Moves the views of buffer `b` to its front, in place (no second copy of a scan's buffer), and
// cuts off the rest. Left as it was when a view does not fit in it or two views overlap (not
// ours to judge), or when none of its views is kept (dropping the buffer would renumber
// buffers, which something we do not follow may refer to).
void pack_buffer(tinygltf::Model& model, int b) {
  std::vector<unsigned char>& data = model.buffers[b].data;
  std::vector<tinygltf::BufferView*> views;
  for (tinygltf::BufferView& view : model.bufferViews) {
    if (view.buffer != b) continue;
    if (view.byteOffset > data.size() || view.byteLength > data.size() - view.byteOffset) return;
    views.push_back(&view);
  }
  if (views.empty()) return;
  std::sort(views.begin(), views.end(), [](auto* x, auto* y) { return x->byteOffset < y->byteOffset; });
  for (std::size_t k = 1; k < views.size(); ++k)
    if (views[k]->byteOffset < views[k - 1]->byteOffset + views[k - 1]->byteLength) return;
  std::size_t end = 0;
  for (tinygltf::BufferView* view : views) {
    // The first offset from `end` on with the view's old offset modulo 4, so that every accessor
    // keeps its alignment; never past the old offset, so the move only goes to the front.
    const std::size_t at = end + ((view->byteOffset - end) & 3);
    std::memmove(data.data() + at, data.data() + view->byteOffset, view->byteLength);
    view->byteOffset = at;
    end = at + view->byteLength;
  }
  data.resize(end);
}

}  // namespace

bool drop_unreferenced_data(tinygltf::Model& model) {
  if (!only_known_extensions(model)) return false;
  const std::vector<bool> used_views = drop_unused_accessors(model);
  const std::vector<int> view_map = renumbering(used_views);
  std::vector<tinygltf::BufferView> kept;
  for (std::size_t i = 0; i < model.bufferViews.size(); ++i)
    if (used_views[i]) kept.push_back(std::move(model.bufferViews[i]));
  model.bufferViews = std::move(kept);
  for_each_view_ref(model, [&](int& v) {
    if (in_range(v, view_map.size())) v = view_map[v];
  });
  for (std::size_t b = 0; b < model.buffers.size(); ++b) pack_buffer(model, static_cast<int>(b));
  return true;
}

}  // namespace md
