// OFF and OBJ: text formats, read with the bounds-checked TextScanner.
#include <charconv>
#include <string>
#include <vector>

#include "io/simple_formats.h"
#include "io/text_scanner.h"

namespace md {

void append_double(std::string& out, double value) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, value);
  out.append(buf, r.ptr);
}

namespace {

// Adds the fan triangulation of `polygon` to `mesh`, checking the limit first.
Status add_polygon(const std::vector<uint32_t>& polygon, const ReadLimits& limits, TriMesh& mesh) {
  if (polygon.size() < 3) return InvalidInput("a face has fewer than 3 vertices");
  if (mesh.triangles.size() + polygon.size() - 2 > limits.max_triangles)
    return LimitExceeded("more than " + std::to_string(limits.max_triangles) + " triangles");
  for (std::size_t k = 1; k + 1 < polygon.size(); ++k)
    mesh.triangles.push_back({polygon[0], polygon[k], polygon[k + 1]});
  return Status::Ok();
}

}  // namespace

StatusOr<TriMesh> read_off(std::string_view bytes, const ReadLimits& limits) {
  TextScanner in(bytes);
  const std::string_view magic = in.token();
  if (magic != "OFF") return InvalidInput("not an OFF file: it must start with 'OFF'");
  int64_t nv = 0, nf = 0, ne = 0;
  if (!in.integer(nv) || !in.integer(nf) || !in.integer(ne) || nv < 0 || nf < 0)
    return InvalidInput("OFF header must give vertex, face and edge counts");
  if (static_cast<uint64_t>(nv) > limits.max_vertices)
    return LimitExceeded("OFF declares " + std::to_string(nv) + " vertices; the limit is " +
                         std::to_string(limits.max_vertices));
  if (static_cast<uint64_t>(nf) > limits.max_triangles)
    return LimitExceeded("OFF declares " + std::to_string(nf) + " faces; the limit is " +
                         std::to_string(limits.max_triangles) + " triangles");
  // Each vertex takes at least 6 bytes ("0 0 0 ") and each face 8 ("3 0 1 2 "): a file that
  // declares more than it can hold is refused before anything is allocated.
  if (static_cast<uint64_t>(nv) * 6 + static_cast<uint64_t>(nf) * 8 > in.remaining() + 16)
    return InvalidInput("OFF header declares more vertices and faces than the file holds");
  TriMesh mesh;
  mesh.positions.resize(static_cast<std::size_t>(nv));
  for (Vec3& p : mesh.positions) {
    if (!in.number(p.x()) || !in.number(p.y()) || !in.number(p.z()))
      return InvalidInput("OFF vertex " + std::to_string(&p - mesh.positions.data()) +
                          " is truncated or not a number");
    in.line();  // optional colour and other values after x y z
  }
  mesh.triangles.reserve(static_cast<std::size_t>(nf));
  std::vector<uint32_t> polygon;
  for (int64_t f = 0; f < nf; ++f) {
    int64_t k = 0;
    if (!in.integer(k) || k < 3 || static_cast<uint64_t>(k) > in.remaining())
      return InvalidInput("OFF face " + std::to_string(f) + " is truncated or has a bad vertex count");
    polygon.clear();
    for (int64_t c = 0; c < k; ++c) {
      int64_t idx = 0;
      if (!in.integer(idx)) return InvalidInput("OFF face " + std::to_string(f) + " is truncated");
      if (idx < 0 || idx >= nv)
        return InvalidInput("OFF face " + std::to_string(f) + " refers to vertex " + std::to_string(idx) +
                            " of " + std::to_string(nv));
      polygon.push_back(static_cast<uint32_t>(idx));
    }
    in.line();  // optional face colour
    MD_RETURN_IF_ERROR(add_polygon(polygon, limits, mesh));
  }
  return mesh;
}

std::string write_off(const TriMesh& mesh) {
  std::string out =
      "OFF\n" + std::to_string(mesh.vertex_count()) + " " + std::to_string(mesh.face_count()) + " 0\n";
  out.reserve(out.size() + mesh.vertex_count() * 60 + mesh.face_count() * 24);
  for (const Vec3& p : mesh.positions) {
    for (int k = 0; k < 3; ++k) {
      append_double(out, p[k]);
      out += k < 2 ? ' ' : '\n';
    }
  }
  for (const Triangle& t : mesh.triangles)
    out += "3 " + std::to_string(t[0]) + " " + std::to_string(t[1]) + " " + std::to_string(t[2]) + "\n";
  return out;
}

namespace {

// One OBJ face corner "v", "v/vt", "v//vn" or "v/vt/vn"; negative indices count from the end.
bool parse_obj_corner(std::string_view token, std::size_t vertex_count, uint32_t& index) {
  const std::string_view first = token.substr(0, token.find('/'));
  int64_t value = 0;
  const auto r = std::from_chars(first.data(), first.data() + first.size(), value);
  if (first.empty() || r.ec != std::errc() || r.ptr != first.data() + first.size()) return false;
  const int64_t resolved = value < 0 ? static_cast<int64_t>(vertex_count) + value : value - 1;
  if (value == 0 || resolved < 0 || resolved >= static_cast<int64_t>(vertex_count)) return false;
  index = static_cast<uint32_t>(resolved);
  return true;
}

}  // namespace

StatusOr<TriMesh> read_obj(std::string_view bytes, const ReadLimits& limits) {
  TextScanner in(bytes);
  TriMesh mesh;
  std::vector<uint32_t> polygon;
  std::size_t line_number = 0;
  while (!in.at_end()) {
    TextScanner line(in.line());
    ++line_number;
    const std::string_view keyword = line.token();
    if (keyword == "v") {
      if (mesh.positions.size() >= limits.max_vertices)
        return LimitExceeded("more than " + std::to_string(limits.max_vertices) + " vertices");
      Vec3 p;
      if (!line.number(p.x()) || !line.number(p.y()) || !line.number(p.z()))
        return InvalidInput("OBJ line " + std::to_string(line_number) + ": a vertex needs three numbers");
      mesh.positions.push_back(p);
    } else if (keyword == "f") {
      polygon.clear();
      for (std::string_view t = line.token(); !t.empty(); t = line.token()) {
        uint32_t index = 0;
        if (!parse_obj_corner(t, mesh.positions.size(), index))
          return InvalidInput("OBJ line " + std::to_string(line_number) + ": face corner '" + std::string(t) +
                              "' is not a vertex defined before it");
        polygon.push_back(index);
      }
      Status s = add_polygon(polygon, limits, mesh);
      if (!s.ok()) return Status(s.code(), "OBJ line " + std::to_string(line_number) + ": " + s.message());
    }
  }
  return mesh;
}

std::string write_obj(const TriMesh& mesh) {
  std::string out = "# meshdenoise\n";
  out.reserve(mesh.vertex_count() * 62 + mesh.face_count() * 24);
  for (const Vec3& p : mesh.positions) {
    out += "v";
    for (int k = 0; k < 3; ++k) {
      out += ' ';
      append_double(out, p[k]);
    }
    out += '\n';
  }
  for (const Triangle& t : mesh.triangles)
    out += "f " + std::to_string(t[0] + 1) + " " + std::to_string(t[1] + 1) + " " + std::to_string(t[2] + 1) +
           "\n";
  return out;
}

}  // namespace md
