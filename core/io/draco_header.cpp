#include "io/draco_header.h"

#include <cstring>
#include <string>

namespace md {

namespace {

// Little-endian reads over the stream, as draco::DecoderBuffer does them.
struct ByteReader {
  std::string_view bytes;
  std::size_t at = 0;

  bool u8(uint8_t& v) {
    if (at + 1 > bytes.size()) return false;
    v = static_cast<uint8_t>(bytes[at++]);
    return true;
  }
  bool u16(uint16_t& v) {
    uint8_t lo, hi;
    if (!u8(lo) || !u8(hi)) return false;
    v = static_cast<uint16_t>(lo | hi << 8);
    return true;
  }
  bool u32(uint32_t& v) {
    v = 0;
    for (int k = 0; k < 4; ++k) {
      uint8_t b;
      if (!u8(b)) return false;
      v |= static_cast<uint32_t>(b) << (8 * k);
    }
    return true;
  }
  // Draco's DecodeVarint<uint32_t>: 7 bits per byte, low group first, at most 6 bytes.
  bool varint(uint32_t& v) {
    uint64_t value = 0;
    for (int k = 0; k < 6; ++k) {
      uint8_t b;
      if (!u8(b)) return false;
      value |= static_cast<uint64_t>(b & 0x7f) << (7 * k);
      if (!(b & 0x80)) {
        v = static_cast<uint32_t>(value);
        return true;
      }
    }
    return false;
  }
  bool skip(std::size_t n) {
    if (n > bytes.size() - at) return false;
    at += n;
    return true;
  }
  std::size_t remaining() const { return bytes.size() - at; }
};

// One metadata record (MetadataDecoder::DecodeMetadata): [name,] entries, sub-metadata count.
bool skip_metadata_record(ByteReader& in, bool named, uint32_t& sub_records) {
  uint8_t name_length;
  if (named && (!in.u8(name_length) || !in.skip(name_length))) return false;
  uint32_t entries;
  if (!in.varint(entries)) return false;
  for (uint32_t e = 0; e < entries; ++e) {
    uint32_t data_size;
    if (!in.u8(name_length) || !in.skip(name_length) || !in.varint(data_size) || data_size == 0 ||
        !in.skip(data_size))
      return false;
  }
  return in.varint(sub_records) && sub_records <= in.remaining();
}

// A metadata tree: the root and, depth-first, every sub-metadata (all records share one shape,
// so skipping needs only the count of records still to come).
bool skip_metadata(ByteReader& in) {
  uint32_t pending;
  if (!skip_metadata_record(in, false, pending)) return false;
  while (pending > 0) {
    uint32_t children;
    if (!skip_metadata_record(in, true, children)) return false;
    pending = pending - 1 + children;
    if (pending > in.remaining()) return false;
  }
  return true;
}

// MetadataDecoder::DecodeGeometryMetadata: per-attribute trees, then the geometry's own.
bool skip_geometry_metadata(ByteReader& in) {
  uint32_t attributes;
  if (!in.varint(attributes) || attributes > in.remaining()) return false;
  for (uint32_t a = 0; a < attributes; ++a) {
    uint32_t unique_id;
    if (!in.varint(unique_id) || !skip_metadata(in)) return false;
  }
  return skip_metadata(in);
}

// A count stored raw (u32) before bitstream version `varint_from`, as a varint from it on.
bool count(ByteReader& in, int version, int varint_from, uint64_t& out) {
  uint32_t v;
  if (!(version < varint_from ? in.u32(v) : in.varint(v))) return false;
  out = v;
  return true;
}

}  // namespace

StatusOr<DracoDeclared> read_draco_declared(std::string_view bytes) {
  ByteReader in{bytes};
  auto truncated = [] {
    return InvalidInput("the Draco stream ends or is malformed before its face and vertex counts");
  };
  if (bytes.size() < 5 || std::memcmp(bytes.data(), "DRACO", 5) != 0)
    return InvalidInput("not a Draco stream (no DRACO magic)");
  in.at = 5;
  DracoDeclared d;
  uint8_t major, minor, type, method;
  uint16_t flags;
  if (!in.u8(major) || !in.u8(minor) || !in.u8(type) || !in.u8(method) || !in.u16(flags)) return truncated();
  d.version_major = major;
  d.version_minor = minor;
  d.mesh = type == 1;
  d.edgebreaker = method == 1;
  if (major > 2 || (major == 2 && minor > 2) || major == 0)
    return Unsupported("Draco bitstream version " + std::to_string(major) + "." + std::to_string(minor) +
                       " is not supported");
  if (!d.mesh) return d;  // point clouds are refused by the caller
  if (method > 1) return InvalidInput("unknown Draco encoder method " + std::to_string(method));
  const int version = major * 256 + minor;  // DRACO_BITSTREAM_VERSION
  if ((flags & 0x8000) && !skip_geometry_metadata(in)) return truncated();
  if (d.edgebreaker) {
    uint8_t traversal;
    uint64_t new_vertices;
    if (!in.u8(traversal)) return truncated();
    if (version < 0x0202 && !count(in, version, 0x0200, new_vertices)) return truncated();
    if (!count(in, version, 0x0200, d.vertices) || !count(in, version, 0x0200, d.faces)) return truncated();
  } else if (!count(in, version, 0x0202, d.faces) || !count(in, version, 0x0202, d.vertices)) {
    return truncated();
  }
  d.remaining = in.remaining();
  return d;
}

Status check_draco_declared(std::string_view bytes, const ReadLimits& limits) {
  MD_ASSIGN_OR_RETURN(const DracoDeclared d, read_draco_declared(bytes));
  if (!d.mesh) return Status::Ok();
  const uint64_t per_byte = limits.max_draco_elements_per_byte;
  const uint64_t room = per_byte == 0 ? UINT64_MAX : per_byte * (d.remaining + 1);
  auto refuse = [&](const char* what, uint64_t n, uint64_t limit, bool by_size) {
    return LimitExceeded(
        "the Draco stream declares " + std::to_string(n) + " " + what +
        (by_size ? " in " + std::to_string(d.remaining) + " bytes, more than such a stream can hold"
                 : "; the limit is " + std::to_string(limit)));
  };
  if (d.faces > limits.max_triangles) return refuse("triangles", d.faces, limits.max_triangles, false);
  if (d.vertices > limits.max_vertices) return refuse("vertices", d.vertices, limits.max_vertices, false);
  if (d.faces > room) return refuse("triangles", d.faces, 0, true);
  if (d.vertices > room) return refuse("vertices", d.vertices, 0, true);
  return Status::Ok();
}

}  // namespace md
