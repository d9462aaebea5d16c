#include "mesh/shapes.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <random>

namespace md::shapes {

TriMesh subdivided_octahedron(int levels) {
  TriMesh m;
  m.positions = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  m.triangles = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> midpoint;
    auto mid = [&](uint32_t a, uint32_t b) {
      const auto key = std::minmax(a, b);
      auto it = midpoint.find(key);
      if (it != midpoint.end()) return it->second;
      m.positions.push_back(0.5 * (m.positions[a] + m.positions[b]));
      const uint32_t id = static_cast<uint32_t>(m.positions.size() - 1);
      midpoint[key] = id;
      return id;
    };
    std::vector<Triangle> next;
    for (const Triangle& t : m.triangles) {
      const uint32_t ab = mid(t[0], t[1]), bc = mid(t[1], t[2]), ca = mid(t[2], t[0]);
      next.push_back({t[0], ab, ca});
      next.push_back({ab, t[1], bc});
      next.push_back({ca, bc, t[2]});
      next.push_back({ab, bc, ca});
    }
    m.triangles = std::move(next);
  }
  return m;
}

namespace {

// Loop's weight of each neighbour of an interior vertex of valence n (Loop 1987).
double loop_beta(std::size_t n) {
  const double c = 0.375 + 0.25 * std::cos(2.0 * M_PI / static_cast<double>(n));
  return (0.625 - c * c) / static_cast<double>(n);
}

// One round of Loop subdivision (see shapes.h).
TriMesh loop_round(const TriMesh& mesh) {
  const std::size_t vertex_count = mesh.vertex_count(), face_count = mesh.face_count();
  // Every corner's edge (corner k of a face: from its vertex k to k + 1) keyed by its end points,
  // sorted so that the corners of one edge are adjacent; an edge's id is its place in that order.
  std::vector<std::pair<uint64_t, uint32_t>> corners(3 * face_count);
  for (std::size_t f = 0; f < face_count; ++f) {
    for (int k = 0; k < 3; ++k) {
      const auto [lo, hi] = std::minmax(mesh.triangles[f][k], mesh.triangles[f][(k + 1) % 3]);
      corners[3 * f + k] = {(uint64_t{lo} << 32) | hi, static_cast<uint32_t>(3 * f + k)};
    }
  }
  std::sort(corners.begin(), corners.end());
  TriMesh out;
  out.positions.assign(mesh.positions.begin(), mesh.positions.end());  // replaced below
  std::vector<uint32_t> edge_point_of_corner(3 * face_count);
  std::vector<Vec3> ring_sum(vertex_count, Vec3::Zero()), boundary_sum(vertex_count, Vec3::Zero());
  std::vector<uint32_t> valence(vertex_count, 0), boundary_valence(vertex_count, 0);
  const auto& p = mesh.positions;
  for (std::size_t first = 0; first < corners.size();) {
    std::size_t last = first;
    while (last < corners.size() && corners[last].first == corners[first].first) ++last;
    const uint32_t a = static_cast<uint32_t>(corners[first].first >> 32);
    const uint32_t b = static_cast<uint32_t>(corners[first].first & 0xffffffffu);
    const uint32_t point = static_cast<uint32_t>(out.positions.size());
    if (last - first == 2) {  // interior edge: its two opposite vertices join in
      auto opposite = [&](std::size_t c) { return p[mesh.triangles[c / 3][(c % 3 + 2) % 3]]; };
      out.positions.push_back(0.375 * (p[a] + p[b]) + 0.125 * (opposite(corners[first].second) +
                                                               opposite(corners[first + 1].second)));
    } else {  // boundary (or non-manifold) edge: its midpoint, and its ends follow the boundary
      out.positions.push_back(0.5 * (p[a] + p[b]));
      boundary_sum[a] += p[b], boundary_sum[b] += p[a];
      ++boundary_valence[a], ++boundary_valence[b];
    }
    ring_sum[a] += p[b], ring_sum[b] += p[a];
    ++valence[a], ++valence[b];
    for (std::size_t c = first; c < last; ++c) edge_point_of_corner[corners[c].second] = point;
    first = last;
  }
  for (std::size_t v = 0; v < vertex_count; ++v) {
    if (boundary_valence[v] == 2) {
      out.positions[v] = 0.75 * p[v] + 0.125 * boundary_sum[v];
    } else if (boundary_valence[v] == 0 && valence[v] > 0) {
      const double beta = loop_beta(valence[v]);
      out.positions[v] = (1.0 - static_cast<double>(valence[v]) * beta) * p[v] + beta * ring_sum[v];
    }  // a boundary vertex of more than two boundary edges, or an isolated one, stays
  }
  out.triangles.reserve(4 * face_count);
  for (std::size_t f = 0; f < face_count; ++f) {
    const Triangle& t = mesh.triangles[f];
    const uint32_t ab = edge_point_of_corner[3 * f], bc = edge_point_of_corner[3 * f + 1],
                   ca = edge_point_of_corner[3 * f + 2];
    out.triangles.push_back({t[0], ab, ca});
    out.triangles.push_back({ab, t[1], bc});
    out.triangles.push_back({ca, bc, t[2]});
    out.triangles.push_back({ab, bc, ca});
  }
  return out;
}

}  // namespace

TriMesh loop_subdivided(const TriMesh& mesh, int levels) {
  TriMesh out = mesh;
  for (int level = 0; level < levels; ++level) out = loop_round(out);
  return out;
}

TriMesh grid_cube(int n) {
  TriMesh m;
  std::map<std::array<int, 3>, uint32_t> ids;  // integer lattice coordinates -> vertex
  auto vertex = [&](std::array<int, 3> c) {
    auto it = ids.find(c);
    if (it != ids.end()) return it->second;
    m.positions.emplace_back(2.0 * c[0] / n - 1.0, 2.0 * c[1] / n - 1.0, 2.0 * c[2] / n - 1.0);
    return ids[c] = static_cast<uint32_t>(m.positions.size() - 1);
  };
  for (int axis = 0; axis < 3; ++axis) {
    for (int side = 0; side < 2; ++side) {
      const int u_axis = (axis + 1) % 3, v_axis = (axis + 2) % 3;
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
          auto at = [&](int a, int b) {
            std::array<int, 3> c{};
            c[axis] = side * n;
            c[u_axis] = a;
            c[v_axis] = b;
            return vertex(c);
          };
          const uint32_t p00 = at(i, j), p10 = at(i + 1, j), p11 = at(i + 1, j + 1), p01 = at(i, j + 1);
          if (side == 1) {  // outward normals: u x v points along +axis
            m.triangles.push_back({p00, p10, p11});
            m.triangles.push_back({p00, p11, p01});
          } else {
            m.triangles.push_back({p00, p11, p10});
            m.triangles.push_back({p00, p01, p11});
          }
        }
      }
    }
  }
  return m;
}

TriMesh folded_sheet(int n, double fold_deg) {
  const double fold = fold_deg * M_PI / 180.0;
  TriMesh m;
  for (int i = 0; i <= n; ++i) {
    for (int j = 0; j <= n; ++j) {
      const double x = 2.0 * i / n - 1.0, y = 2.0 * j / n - 1.0;
      m.positions.push_back(x <= 0 ? Vec3(x, y, 0) : Vec3(x * std::cos(fold), y, x * std::sin(fold)));
    }
  }
  auto id = [&](int i, int j) { return static_cast<uint32_t>(i * (n + 1) + j); };
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      m.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  }
  return m;
}

TriMesh capped_cylinder(int around, int rings, double length) {
  TriMesh m;
  for (int k = 0; k <= rings; ++k) {
    for (int j = 0; j < around; ++j) {
      const double a = 2 * M_PI * j / around;
      m.positions.emplace_back(std::cos(a), std::sin(a), length * (double(k) / rings - 0.5));
    }
  }
  auto id = [&](int k, int j) { return static_cast<uint32_t>(k * around + (j + around) % around); };
  const uint32_t bottom = static_cast<uint32_t>(m.positions.size()), top = bottom + 1;
  m.positions.emplace_back(0, 0, -0.5 * length);
  m.positions.emplace_back(0, 0, 0.5 * length);
  for (int j = 0; j < around; ++j) {
    for (int k = 0; k < rings; ++k) {
      m.triangles.push_back({id(k, j), id(k, j + 1), id(k + 1, j + 1)});
      m.triangles.push_back({id(k, j), id(k + 1, j + 1), id(k + 1, j)});
    }
    m.triangles.push_back({bottom, id(0, j + 1), id(0, j)});
    m.triangles.push_back({top, id(rings, j), id(rings, j + 1)});
  }
  return m;
}

TriMesh star_prism(int tips, int per_side, int rings, double inner) {
  const int around = 2 * tips * per_side;
  TriMesh m = capped_cylinder(around, rings, 2.0);
  // Side vertex j of each ring lies on the straight side from corner j / per_side to the next.
  auto corner = [&](int k) {
    const double a = 2 * M_PI * k / (2 * tips), r = k % 2 == 0 ? 1.0 : inner;
    return Vec3(r * std::cos(a), r * std::sin(a), 0.0);
  };
  for (int k = 0; k <= rings; ++k) {
    for (int j = 0; j < around; ++j) {
      const int side = j / per_side;
      const double t = static_cast<double>(j % per_side) / per_side;
      const Vec3 p = (1.0 - t) * corner(side) + t * corner(side + 1);
      Vec3& q = m.positions[static_cast<std::size_t>(k * around + j)];
      q.x() = p.x();
      q.y() = p.y();
    }
  }
  return m;
}

TriMesh cone(int around, int rings) {
  TriMesh m;
  m.positions.emplace_back(0, 0, 1);  // the apex
  for (int k = 1; k <= rings; ++k) {
    for (int j = 0; j < around; ++j) {
      const double t = static_cast<double>(k) / rings, a = 2 * M_PI * j / around;
      m.positions.emplace_back(t * std::cos(a), t * std::sin(a), 1 - t);
    }
  }
  auto id = [&](int k, int j) { return static_cast<uint32_t>(1 + (k - 1) * around + (j + around) % around); };
  const uint32_t base = static_cast<uint32_t>(m.positions.size());
  m.positions.emplace_back(0, 0, 0);
  for (int j = 0; j < around; ++j) {
    m.triangles.push_back({0, id(1, j), id(1, j + 1)});
    for (int k = 1; k < rings; ++k) {
      m.triangles.push_back({id(k, j), id(k + 1, j), id(k + 1, j + 1)});
      m.triangles.push_back({id(k, j), id(k + 1, j + 1), id(k, j + 1)});
    }
    m.triangles.push_back({base, id(rings, j + 1), id(rings, j)});
  }
  return m;
}

TriMesh cut_corner_cube(int n, double plane) {
  TriMesh m = grid_cube(n);
  for (Vec3& p : m.positions) {
    const double over = p.sum() - plane;
    if (over > 0) p -= Vec3::Constant(over / 3.0);  // onto the plane x + y + z = plane
  }
  return m;
}

TriMesh torus(double R, double r, int u, int v) {
  TriMesh m;
  for (int i = 0; i < u; ++i) {
    for (int j = 0; j < v; ++j) {
      const double a = 2 * M_PI * i / u, b = 2 * M_PI * j / v;
      m.positions.emplace_back((R + r * std::cos(b)) * std::cos(a), (R + r * std::cos(b)) * std::sin(a),
                               r * std::sin(b));
    }
  }
  auto id = [&](int i, int j) { return static_cast<uint32_t>(((i + u) % u) * v + (j + v) % v); };
  for (int i = 0; i < u; ++i) {
    for (int j = 0; j < v; ++j) {
      m.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  }
  return m;
}

TriMesh bumped_sphere(int levels, double height, double width) {
  TriMesh m = subdivided_octahedron(levels);
  const Vec3 tips[] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (Vec3& p : m.positions) {
    const Vec3 direction = p.normalized();
    double radius = 1.0;
    for (const Vec3& tip : tips) {
      const double angle = std::acos(std::clamp(direction.dot(tip), -1.0, 1.0));
      radius += height * std::exp(-angle * angle / (2.0 * width * width));
    }
    p = radius * direction;
  }
  return m;
}

TriMesh add_noise(const TriMesh& mesh, double sigma_rel, uint32_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const double sigma = sigma_rel * mean_edge_length(mesh);
  TriMesh out = mesh;
  for (Vec3& p : out.positions) {
    Vec3 dir(gauss(rng), gauss(rng), gauss(rng));
    dir.normalize();
    p += sigma * gauss(rng) * dir;
  }
  return out;
}

TriMesh add_normal_noise(const TriMesh& mesh, double sigma_rel, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss;
  const std::vector<Vec3> normals = vertex_normals_by_index(mesh);
  const double step = sigma_rel * mean_edge_length(mesh);
  TriMesh out = mesh;
  for (std::size_t v = 0; v < out.vertex_count(); ++v) out.positions[v] += step * gauss(rng) * normals[v];
  return out;
}

TriMesh add_spikes(const TriMesh& mesh, double fraction, double amplitude_rel, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uniform;
  const std::vector<Vec3> normals = vertex_normals_by_index(mesh);
  const double step = amplitude_rel * mean_edge_length(mesh);
  TriMesh out = mesh;
  for (std::size_t v = 0; v < out.vertex_count(); ++v)
    if (uniform(rng) < fraction) out.positions[v] += (uniform(rng) < 0.5 ? -step : step) * normals[v];
  return out;
}

}  // namespace md::shapes
