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
  static const char* const kKnown[] = {kDraco,
                                       "KHR_mesh_quantization",
                                       "KHR_lights_punctual",
                                       "KHR_materials_variants",
                                       "KHR_xmp_json_ld",
                                       "KHR_texture_transform",
                                       "KHR_texture_basisu",
                                       "EXT_texture_webp",
                                       "EXT_texture_avif"};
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

// Listed in extensionsUsed or not (an input may forget to list one), wherever it sits.
bool only_known_extensions(const tinygltf::Model& model) {
  for (const std::string& name : model.extensionsUsed)
    if (!holds_no_hidden_reference(name)) return false;
  if (!extensions_are_known(model.extensions)) return false;
  for (const tinygltf::Mesh& mesh : model.meshes)
    if (!extensions_are_known(mesh.extensions) || !all_extensions_known(mesh.primitives)) return false;
  return all_extensions_known(model.nodes) && all_extensions_known(model.accessors) &&
         all_extensions_known(model.bufferViews) && all_extensions_known(model.buffers) &&
         all_extensions_known(model.images) && all_extensions_known(model.skins) &&
         all_extensions_known(model.animations) && all_extensions_known(model.materials) &&
         all_extensions_known(model.textures) && all_extensions_known(model.samplers) &&
         all_extensions_known(model.scenes) && all_extensions_known(model.cameras);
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
// primitives; Draco's index is copied out, and written back when f changed it.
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
      const int before = view;
      f(view);
      if (view != before) set_draco_view(prim, view);
    }
  }
}

bool in_range(int index, std::size_t size) { return index >= 0 && static_cast<std::size_t>(index) < size; }

// Drops the items of `items` (model.accessors or model.bufferViews) that no reference visited
// by for_each_ref(model, f) names, keeping the order of the rest, and renumbers the references.
template <typename T, typename ForEachRef>
void drop_unreferenced(tinygltf::Model& model, std::vector<T>& items, ForEachRef&& for_each_ref) {
  std::vector<bool> used(items.size(), false);
  for_each_ref(model, [&](int& i) {
    if (in_range(i, used.size())) used[i] = true;
  });
  std::vector<int> new_index(items.size(), -1);
  std::vector<T> kept;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (!used[i]) continue;
    new_index[i] = static_cast<int>(kept.size());
    kept.push_back(std::move(items[i]));
  }
  items = std::move(kept);
  for_each_ref(model, [&](int& i) {
    if (in_range(i, new_index.size())) i = new_index[i];
  });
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
  // Accessors first: the views only they used become unreferenced with them.
  drop_unreferenced(model, model.accessors,
                    [](tinygltf::Model& m, auto&& f) { for_each_accessor_ref(m, f); });
  drop_unreferenced(model, model.bufferViews, [](tinygltf::Model& m, auto&& f) { for_each_view_ref(m, f); });
  for (std::size_t b = 0; b < model.buffers.size(); ++b) pack_buffer(model, static_cast<int>(b));
  return true;
}

}  // namespace md
