#include "robustness_cases.h"

#include <array>
#include <cmath>
#include <map>
#include <optional>
#include <random>
#include <set>

#include "bench_common.h"
#include "mesh/shapes.h"

namespace md::bench {

namespace {

// Vertices on an integer lattice (units of 1/n), each made once: the surfaces below are grids.
class LatticeMesh {
 public:
  explicit LatticeMesh(int n) : n_(n) {}

  uint32_t vertex(const std::array<int, 3>& c) {
    auto [it, added] = ids_.try_emplace(c, static_cast<uint32_t>(mesh_.positions.size()));
    if (added) mesh_.positions.emplace_back(double(c[0]) / n_, double(c[1]) / n_, double(c[2]) / n_);
    return it->second;
  }

  // The unit square of cell `cell` facing -axis (side 0) or +axis (side 1), as n x n quads of two
  // triangles each, wound outward.
  void add_face(const std::array<int, 3>& cell, int axis, int side) {
    const int u_axis = (axis + 1) % 3, v_axis = (axis + 2) % 3;  // u x v = +axis
    for (int i = 0; i < n_; ++i) {
      for (int j = 0; j < n_; ++j) {
        auto at = [&](int a, int b) {
          std::array<int, 3> c{};
          c[axis] = (cell[axis] + side) * n_;
          c[u_axis] = cell[u_axis] * n_ + a;
          c[v_axis] = cell[v_axis] * n_ + b;
          return vertex(c);
        };
        const uint32_t p00 = at(i, j), p10 = at(i + 1, j), p11 = at(i + 1, j + 1), p01 = at(i, j + 1);
        if (side == 1) {
          mesh_.triangles.push_back({p00, p10, p11});
          mesh_.triangles.push_back({p00, p11, p01});
        } else {
          mesh_.triangles.push_back({p00, p11, p10});
          mesh_.triangles.push_back({p00, p01, p11});
        }
      }
    }
  }

  TriMesh take() { return std::move(mesh_); }

 private:
  int n_;
  std::map<std::array<int, 3>, uint32_t> ids_;
  TriMesh mesh_;
};

// The surface of a union of unit cubes: every cell face that no other cell shares.
TriMesh voxel_surface(const std::set<std::array<int, 3>>& cells, int n) {
  LatticeMesh lattice(n);
  for (const auto& cell : cells) {
    for (int axis = 0; axis < 3; ++axis) {
      for (int side = 0; side < 2; ++side) {
        std::array<int, 3> beside = cell;
        beside[axis] += side ? 1 : -1;
        if (!cells.count(beside)) lattice.add_face(cell, axis, side);
      }
    }
  }
  return lattice.take();
}

// The grid cube without its top face (and the vertices only that face used): a boundary loop.
TriMesh open_box(int n) {
  const TriMesh cube = shapes::grid_cube(n);
  TriMesh out;
  std::vector<uint32_t> index(cube.vertex_count(), UINT32_MAX);
  for (Triangle t : cube.triangles) {
    if (cube.positions[t[0]].z() + cube.positions[t[1]].z() + cube.positions[t[2]].z() > 2.999) continue;
    for (uint32_t& v : t) {
      if (index[v] == UINT32_MAX) {
        index[v] = static_cast<uint32_t>(out.positions.size());
        out.positions.push_back(cube.positions[v]);
      }
      v = index[v];
    }
    out.triangles.push_back(t);
  }
  return out;
}

}  // namespace

TriMesh bumpy_sphere(int levels, double bump) {
  TriMesh m = shapes::subdivided_octahedron(levels);
  for (Vec3& p : m.positions) {
    const Vec3 u = p.normalized();
    p = u * (1.0 + bump * std::sin(4 * u.x() + 1) * std::cos(3 * u.y()) * std::sin(5 * u.z() + 0.5));
  }
  return m;
}

TriMesh l_block(int n) { return voxel_surface({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, n); }

TriMesh add_isotropic_noise(const TriMesh& mesh, double sigma_rel, uint32_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, sigma_rel * mean_edge_length(mesh) / std::sqrt(3.0));
  TriMesh out = mesh;
  for (Vec3& p : out.positions) p += Vec3(gauss(rng), gauss(rng), gauss(rng));
  return out;
}

std::vector<RobustnessCase> robustness_cases(const std::filesystem::path& shared_data,
                                             std::vector<std::string>& skipped, uint32_t first_seed) {
  namespace s = shapes;
  std::vector<RobustnessCase> cases;
  uint32_t seed = first_seed;  // each case its own noise
  enum class Noise { kRandomDirection, kIsotropic, kAlongNormal, kSpikes, kRandomDirectionAndSpikes };
  auto add = [&](const char* family, const std::string& mesh, const TriMesh& clean, double level,
                 Noise kind = Noise::kRandomDirection) {
    static const char* const names[] = {"Gaussian", "3D Gaussian", "Gaussian along the normal",
                                        "spikes of 1 edge, fraction", "Gaussian"};
    char noise[96];
    std::snprintf(noise, sizeof noise, "%s %g%s", names[static_cast<int>(kind)], level,
                  kind == Noise::kRandomDirectionAndSpikes ? " and spikes of 1 edge, fraction 0.05" : "");
    TriMesh noisy = kind == Noise::kIsotropic     ? add_isotropic_noise(clean, level, seed)
                    : kind == Noise::kAlongNormal ? s::add_normal_noise(clean, level, seed)
                    : kind == Noise::kSpikes      ? s::add_spikes(clean, level, 1.0, seed)
                    : kind == Noise::kRandomDirectionAndSpikes
                        ? s::add_spikes(s::add_noise(clean, level, seed), 0.05, 1.0, seed + 500)
                        : s::add_noise(clean, level, seed);
    cases.push_back({family, mesh, noise, clean, std::move(noisy)});
    ++seed;
  };
  std::string why;  // the messages below name the file
  const std::optional<TriMesh> bunny = read_off_file(shared_data / "sources" / "bunny_npm.off", why);
  const std::optional<TriMesh> fandisk = read_off_file(shared_data / "sources" / "fandisk.off", why);
  if (!bunny) skipped.push_back("the coarse bunny (../shared/data/sources/bunny_npm.off is absent)");
  if (!fandisk) skipped.push_back("the FanDisk cases (../shared/data/sources/fandisk.off is absent)");

  const char* organic = "coarse organic";
  if (bunny)
    for (double sigma : {0.1, 0.2}) add(organic, "bunny 3,674 triangles", *bunny, sigma);
  for (double sigma : {0.1, 0.2}) add(organic, "bumpy sphere 512 triangles", bumpy_sphere(3, 0.15), sigma);
  add(organic, "bumpy sphere 2,048 triangles", bumpy_sphere(4, 0.15), 0.2);

  const char* fold = "open sheet with a fold";
  add(fold, "sheet folded 60 deg", s::folded_sheet(24, 60), 0.2);
  for (double sigma : {0.2, 0.3}) add(fold, "sheet folded 90 deg", s::folded_sheet(24, 90), sigma);

  const char* isotropic = "isotropic noise, sharp shapes";
  for (double sigma : {0.2, 0.3}) add(isotropic, "cube 16x16", s::grid_cube(16), sigma, Noise::kIsotropic);
  add(isotropic, "octahedron", s::subdivided_octahedron(4), 0.3, Noise::kIsotropic);
  if (fandisk) add(isotropic, "FanDisk", *fandisk, 0.2, Noise::kIsotropic);

  const char* thin = "anisotropic triangles";
  for (double sigma : {0.1, 0.2})
    add(thin, "cylinder, 7.6:1 triangles", s::capped_cylinder(48, 4, 4.0), sigma);
  TriMesh box = s::grid_cube(16);  // 4:1 triangles: the box stretched along x
  for (Vec3& p : box.positions) p[0] *= 4.0;
  add(thin, "box, 4:1 triangles", box, 0.2);

  const char* corners = "corners";
  for (double sigma : {0.1, 0.2}) add(corners, "cube, corner cut", s::cut_corner_cube(16, 2.0), sigma);
  for (double sigma : {0.1, 0.2}) add(corners, "L block", l_block(8), sigma);
  if (fandisk) add(corners, "FanDisk", *fandisk, 0.1);

  const char* other = "other noise and sampling";  // the first round's cases
  add(other, "cube 16x16", s::grid_cube(16), 0.3, Noise::kAlongNormal);
  add(other, "torus", s::torus(1.0, 0.4, 64, 32), 0.3, Noise::kAlongNormal);
  add(other, "cube 16x16", s::grid_cube(16), 0.1, Noise::kSpikes);
  add(other, "torus", s::torus(1.0, 0.4, 64, 32), 0.1, Noise::kSpikes);
  TriMesh graded = s::grid_cube(16);  // x -> sign(x) x^2 keeps every face planar, sizes vary 30:1
  for (Vec3& p : graded.positions) p[0] = std::copysign(p[0] * p[0], p[0]);
  add(other, "cube, graded sizes", graded, 0.3);
  add(other, "open box", open_box(16), 0.3);

  // Finely tessellated smooth shapes at low noise, as scanners deliver them: the first-difference
  // noise estimate exceeds the second there too (the surface bends between faces), though what
  // bends is smooth, not detail; the shorter stop of the coarse organic family must not take
  // them for it.
  const char* fine = "fine smooth shapes, low noise";
  if (bunny)
    for (double sigma : {0.05, 0.1})
      add(fine, "bunny subdivided, 14,696 triangles", s::loop_subdivided(*bunny, 1), sigma);
  add(fine, "torus 48x24", s::torus(1.0, 0.4, 48, 24), 0.05);

  // A corner cut whose facet is one vertex's ring, the smallest a mesh can carry (added last, so
  // that the cases before keep their seeds).
  add(corners, "cube 8x8, corner cut of one ring", s::cut_corner_cube(8, 2.4), 0.1);

  // Impulse outliers among Gaussian noise, as scanners deliver them (a spike of one edge on 5 % of
  // the vertices, their own seed): the spikes inflate the noise estimate and stand close to it.
  add(other, "torus", s::torus(1.0, 0.4, 64, 32), 0.1, Noise::kRandomDirectionAndSpikes);
  if (fandisk) add(other, "FanDisk", *fandisk, 0.1, Noise::kRandomDirectionAndSpikes);

  // Tight bumps on a fine smooth mesh at low noise, the subdivided bunny's tips without ../shared:
  // a sphere of 2,048 triangles with six bumps of 0.3 x its radius, 0.1 radians wide (48 of its
  // edges bent 37-62 degrees, half of the others below 5).
  for (double sigma : {0.05, 0.1})
    add(fine, "sphere with six tight bumps, 2,048 triangles", s::bumped_sphere(4, 0.3, 0.1), sigma);

  // A fold below the bilateral filter's range cutoff (52 degrees), as CAD chamfers are, and wide
  // bumps whose first round takes some of their bend with the noise, as the tight ones' does
  // (added last).
  add(fold, "sheet folded 45 deg", s::folded_sheet(24, 45), 0.1);
  add(fine, "sphere with six wide bumps, 2,048 triangles", s::bumped_sphere(4, 0.15, 0.15), 0.05);

  // Corner cuts of other sizes (added last): a finer cube cut nearer its corner, whose slanted
  // creases' band of triangles the fold sides can take for a side, and a coarser one at low
  // noise, where the input's Hausdorff distance is small beside the corners' rounding.
  add(corners, "cube 20x20, corner cut at 1.8", s::cut_corner_cube(20, 1.8), 0.1);
  add(corners, "cube 12x12, corner cut at 2.2", s::cut_corner_cube(12, 2.2), 0.05);

  // A capped cylinder with more rings than the 7.6:1 one (added last): bent 15 degrees between
  // faces around, with too few crease edges to tell it from a coarse organic mesh but for its rims.
  add(thin, "capped cylinder 24 x 12, 3:1 triangles", s::capped_cylinder(24, 12, 1.0), 0.1);

  // A cone (added last): an apex of 32 faces and a rim whose base fan's faces are far larger than
  // the side's, which the fold test must not take for folded.
  add(corners, "cone 32 x 8", s::cone(32, 8), 0.1);

  // A star prism (added last): tips bent by 122 degrees, past a right angle, which the fold test
  // must not take for folds, and two vertices in three on a crease, which the noise estimate must
  // not take for noise.
  add(corners, "star prism of 12 tips, sides of 2 faces", s::star_prism(12, 2, 8, 0.7), 0.1);
  return cases;
}

}  // namespace md::bench
