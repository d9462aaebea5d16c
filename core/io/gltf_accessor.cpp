// Bounds-checked reading of glTF accessors: every offset, stride and count is checked against
// the buffer that holds it before a byte is read or an element allocated.
#include <cstring>
#include <string>

#include "io/gltf_model.h"

namespace md {

namespace {

std::string where(int accessor) { return "accessor " + std::to_string(accessor); }

// Where the bytes of `count` elements of `element_size` live, after every bounds check.
struct ByteRange {
  const uint8_t* data = nullptr;
  std::size_t stride = 0;
};

StatusOr<ByteRange> locate(const tinygltf::Model& model, int view_index, std::size_t offset,
                           std::size_t count, std::size_t element_size, bool allow_stride,
                           const std::string& what) {
  if (view_index < 0 || static_cast<std::size_t>(view_index) >= model.bufferViews.size())
    return InvalidInput(what + " refers to bufferView " + std::to_string(view_index) +
                        ", which does not exist");
  const tinygltf::BufferView& view = model.bufferViews[view_index];
  if (view.buffer < 0 || static_cast<std::size_t>(view.buffer) >= model.buffers.size())
    return InvalidInput("bufferView " + std::to_string(view_index) +
                        " refers to a buffer that does not exist");
  const std::vector<unsigned char>& buffer = model.buffers[view.buffer].data;
  if (view.byteOffset > buffer.size() || view.byteLength > buffer.size() - view.byteOffset)
    return InvalidInput("bufferView " + std::to_string(view_index) + " lies outside its buffer");
  const std::size_t stride = (allow_stride && view.byteStride != 0) ? view.byteStride : element_size;
  if (stride < element_size) return InvalidInput(what + ": byteStride is smaller than one element");
  if (count > 0) {
    // (count - 1) * stride + element_size bytes from offset must fit in the view; divide, don't multiply.
    if (offset > view.byteLength || element_size > view.byteLength - offset ||
        (count - 1) > (view.byteLength - offset - element_size) / stride)
      return InvalidInput(what + " declares " + std::to_string(count) +
                          " elements but its bufferView holds fewer");
  }
  return ByteRange{buffer.data() + view.byteOffset + offset, stride};
}

double read_component(const uint8_t* p, int type, bool normalized) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      int8_t v;
      std::memcpy(&v, p, 1);
      return normalized ? std::max(v / 127.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: {
      uint8_t v = *p;
      return normalized ? v / 255.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      int16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? std::max(v / 32767.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      uint16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? v / 65535.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case TINYGLTF_COMPONENT_TYPE_INT: {
      int32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    default: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
  }
}

// The accessor's elements as dense bytes in its own component type, with sparse values applied.
StatusOr<std::vector<uint8_t>> dense_bytes(const tinygltf::Model& model, int index, std::size_t max_count,
                                           std::size_t& count, std::size_t& element_size) {
  if (index < 0 || static_cast<std::size_t>(index) >= model.accessors.size())
    return InvalidInput("a primitive refers to " + where(index) + ", which does not exist");
  const tinygltf::Accessor& a = model.accessors[index];
  const std::size_t csize = component_size(a.componentType);
  const int components = tinygltf::GetNumComponentsInType(a.type);
  if (csize == 0 || components <= 0)
    return InvalidInput(where(index) + " has an invalid type or componentType");
  if (a.count > max_count)
    return LimitExceeded(where(index) + " has " + std::to_string(a.count) + " elements; the limit is " +
                         std::to_string(max_count));
  count = a.count;
  element_size = csize * static_cast<std::size_t>(components);
  std::vector<uint8_t> out;
  if (a.bufferView >= 0) {
    MD_ASSIGN_OR_RETURN(const ByteRange range,
                        locate(model, a.bufferView, a.byteOffset, count, element_size, true, where(index)));
    out.resize(count * element_size);
    for (std::size_t i = 0; i < count; ++i)
      std::memcpy(&out[i * element_size], range.data + i * range.stride, element_size);
  } else {
    out.assign(count * element_size, 0);  // no bufferView: zeros, then sparse values
  }
  if (!a.sparse.isSparse) return out;
  const std::size_t sparse_count = static_cast<std::size_t>(a.sparse.count);
  const int index_type = a.sparse.indices.componentType;
  const std::size_t index_size = component_size(index_type);
  if (a.sparse.count < 0 || sparse_count > count || index_size == 0 ||
      index_type == TINYGLTF_COMPONENT_TYPE_FLOAT)
    return InvalidInput(where(index) + " has an invalid sparse block");
  MD_ASSIGN_OR_RETURN(const ByteRange idx,
                      locate(model, a.sparse.indices.bufferView, a.sparse.indices.byteOffset, sparse_count,
                             index_size, false, where(index) + " sparse indices"));
  MD_ASSIGN_OR_RETURN(const ByteRange val,
                      locate(model, a.sparse.values.bufferView, a.sparse.values.byteOffset, sparse_count,
                             element_size, false, where(index) + " sparse values"));
  for (std::size_t k = 0; k < sparse_count; ++k) {
    const double target = read_component(idx.data + k * index_size, index_type, false);
    if (!(target >= 0 && target < static_cast<double>(count)))
      return InvalidInput(where(index) + " sparse index " + std::to_string(target) + " is out of range");
    std::memcpy(&out[static_cast<std::size_t>(target) * element_size], val.data + k * element_size,
                element_size);
  }
  return out;
}

}  // namespace

StatusOr<std::vector<Vec3>> read_positions(const tinygltf::Model& model, int index,
                                           const ReadLimits& limits) {
  std::size_t count = 0, element_size = 0;
  MD_ASSIGN_OR_RETURN(const std::vector<uint8_t> bytes,
                      dense_bytes(model, index, limits.max_vertices, count, element_size));
  const tinygltf::Accessor& a = model.accessors[index];
  if (a.type != TINYGLTF_TYPE_VEC3) return InvalidInput("POSITION " + where(index) + " is not VEC3");
  const std::size_t csize = component_size(a.componentType);
  std::vector<Vec3> positions(count);
  for (std::size_t i = 0; i < count; ++i)
    for (int k = 0; k < 3; ++k)
      positions[i][k] = read_component(&bytes[i * element_size + k * csize], a.componentType, a.normalized);
  return positions;
}

StatusOr<std::vector<uint32_t>> read_indices(const tinygltf::Model& model, int index,
                                             std::size_t vertex_count, const ReadLimits& limits) {
  std::size_t count = 0, element_size = 0;
  MD_ASSIGN_OR_RETURN(const std::vector<uint8_t> bytes,
                      dense_bytes(model, index, 3 * limits.max_triangles + 2, count, element_size));
  const tinygltf::Accessor& a = model.accessors[index];
  if (a.type != TINYGLTF_TYPE_SCALAR || a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT ||
      a.componentType == TINYGLTF_COMPONENT_TYPE_BYTE || a.componentType == TINYGLTF_COMPONENT_TYPE_SHORT ||
      a.componentType == TINYGLTF_COMPONENT_TYPE_INT)
    return InvalidInput("indices " + where(index) + " must be unsigned byte, short or int scalars");
  std::vector<uint32_t> indices(count);
  for (std::size_t i = 0; i < count; ++i) {
    const double v = read_component(&bytes[i * element_size], a.componentType, false);
    if (v >= static_cast<double>(vertex_count))
      return InvalidInput("indices " + where(index) + " element " + std::to_string(i) + " is " +
                          std::to_string(static_cast<uint64_t>(v)) + " but POSITION has " +
                          std::to_string(vertex_count) + " vertices");
    indices[i] = static_cast<uint32_t>(v);
  }
  return indices;
}

StatusOr<RawAttribute> read_raw_attribute(const tinygltf::Model& model, const std::string& semantic,
                                          int index, const ReadLimits& limits) {
  RawAttribute raw;
  std::size_t element_size = 0;
  MD_ASSIGN_OR_RETURN(raw.bytes, dense_bytes(model, index, limits.max_vertices, raw.count, element_size));
  const tinygltf::Accessor& a = model.accessors[index];
  raw.semantic = semantic;
  raw.accessor = index;
  raw.component_type = a.componentType;
  raw.components = tinygltf::GetNumComponentsInType(a.type);
  return raw;
}

}  // namespace md
