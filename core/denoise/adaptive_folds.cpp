// The sides of folds below the range cutoff's floor, and the unfolding of folded faces
// (adaptive_folds.h).
#include "denoise/adaptive_folds.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

#include "denoise/adaptive_regime.h"
#include "util/parallel.h"

namespace md {
namespace adaptive {
namespace {

// The shares and ratios of the rule in adaptive_folds.h.
constexpr double kSideShare = 0.5;      // of a ring that agrees with its face, on either side
constexpr int kMinOthers = 3;           // faces of the other side in the ring
constexpr double kLeastBend = 1.5;      // noise distances between the two sides' normals
constexpr double kInputRatio = 0.5;     // distance to its own side over that to the other, in the input
constexpr double kOthersPassing = 0.5;  // share of the other side that came in on it

// The normals of f's ring split at the noise distance from f's: f's side (f included) and the
// others, each summed.
struct RingSides {
  Vec3 own = Vec3::Zero(), other = Vec3::Zero();
  int others = 0;
};

bool on_fold_side(std::size_t f, const FaceRing& ring, const std::vector<Vec3>& normals,
                  const std::vector<Vec3>& input_normals, const std::vector<double>& agreement,
                  double noise_distance) {
  if (agreement[f] < kSideShare) return false;  // most faces off a plane: no pass over the ring
  const double max_sq = noise_distance * noise_distance;
  const uint32_t first = ring.offsets[f], last = ring.offsets[f + 1];
  auto agrees = [&](uint32_t h) { return (normals[f] - normals[h]).squaredNorm() <= max_sq; };
  RingSides sides;
  sides.own = normals[f];
  for (uint32_t s = first; s < last; ++s) {
    const uint32_t h = ring.faces[s];
    if (agrees(h)) {
      sides.own += normals[h];
    } else {
      sides.other += normals[h];
      ++sides.others;
    }
  }
  if (sides.others < kMinOthers) return false;
  const Vec3 own = sides.own.normalized(), other = sides.other.normalized();
  if ((other - normals[f]).norm() <= kLeastBend * noise_distance) return false;
  const Vec3& came_in = input_normals[f];
  if ((came_in - own).norm() > kInputRatio * (came_in - other).norm()) return false;
  int passing = 0;
  for (uint32_t s = first; s < last; ++s) {
    const uint32_t h = ring.faces[s];
    if (agrees(h)) continue;
    if ((normals[h] - other).squaredNorm() > max_sq || agreement[h] < kSideShare) return false;
    const Vec3& h_came_in = input_normals[h];
    passing += (h_came_in - other).norm() <= kInputRatio * (h_came_in - own).norm();
  }
  return passing >= kOthersPassing * sides.others;
}

}  // namespace

void mark_fold_sides(const FaceRing& ring, const std::vector<Vec3>& normals,
                     const std::vector<Vec3>& input_normals, const std::vector<double>& agreement,
                     double noise_distance, int threads, std::vector<uint8_t>& on_plane) {
  parallel_for(normals.size(), threads, [&](std::size_t f) {
    if (!on_plane[f] && on_fold_side(f, ring, normals, input_normals, agreement, noise_distance))
      on_plane[f] = 1;
  });
}

namespace {

// A fold: a face whose normal has turned by more than 90 degrees from the area-weighted sum of
// the normals of its ring (the faces sharing a vertex with it), where that ring agrees on a side
// (the sum at least kRingAgreement x the ring's area). Noise of about half the edge length on a
// coarse curved mesh makes folds, by pushing a vertex past its neighbours along the surface;
// neither the filter (the range weight keeps the folded normal) nor the vertex update (which moves
// vertices along the normals only) undoes them. A face on a crease or at a corner has neighbours
// on its own side, and the ring's sum leans to that side, but for a feature bent past a right
// angle whose sides are narrow: at a star prism's tips (122 degrees, sides one or two faces wide)
// a side face's ring holds more of the other side, and its sum turns from the face by 90-101
// degrees. There the face keeps **a side of its own**, which a fold does not: the face is turned
// by less than kSideTurn, it is not squeezed (at least kSqueezedArea x the ring's median face
// area: a fold squeezes faces to slivers), and the ring's faces that are within kOwnSideAngle of
// it and not turned weigh the ring's median face area or more. Without it the unfolding pulled
// the tips' corners in (sides of 2 faces at 0.1: Hd_sym 32.6 / 24.8e-3 in, 47.6 / 49.5 out). On
// the corpus at 0.3 and 0.5 no fold has such a side; on a coarse torus at normal noise 0.5 one of
// 18 has. Where a sharp blade's two sides cancel in a small ring (at its end on a border), the
// ring does not agree.
constexpr double kRingAgreement = 0.5;
const double kOwnSideCos = std::cos(15.0 * M_PI / 180.0);    // kOwnSideAngle, 15 degrees
constexpr double kSqueezedArea = 0.4;                        // x the ring's median face area
const double kSideTurnCos = std::cos(105.0 * M_PI / 180.0);  // kSideTurn, 105 degrees
constexpr int kUnfoldPasses = 10;  // the passes stop once no face is folded: 2-3 do it on the corpus
// A ring face weighs its area up to kRingAreaCap x the ring's median face area. Where the ring
// takes in a fan across a crease, its few long faces would outweigh the face's own side: a cone's
// rim faces (32 around, 8 rings, the base a fan) read as folded, and the unfolding pulled the rim
// towards the base's centre (at 0.1, five draws: crease error 4.22 -> 12.18 deg, Hd_sym above the
// input's on all five; with the cap 0.93 and none). A cap of 4 still failed the cone at 0.2.
constexpr double kRingAreaCap = 2.0;

// The median area of the faces of f's ring (0 for an empty ring).
double ring_median_area(const FaceRing& ring, const FaceGeometry& g, std::size_t f) {
  thread_local std::vector<double> areas;
  areas.clear();
  for (uint32_t s = ring.offsets[f]; s < ring.offsets[f + 1]; ++s) areas.push_back(g.areas[ring.faces[s]]);
  return median_of(areas);
}

// How f's normal has turned from its ring's (area-capped) sum: the cosine of the angle, or 1
// where the ring does not agree on a side (below kRingAgreement).
double turn_from_ring(const FaceRing& ring, const FaceGeometry& g, std::size_t f) {
  const uint32_t b = ring.offsets[f], e = ring.offsets[f + 1];
  if (b == e) return 1.0;
  const double cap = kRingAreaCap * ring_median_area(ring, g, f);
  Vec3 around = Vec3::Zero();
  double area = 0.0;
  for (uint32_t s = b; s < e; ++s) {
    const double weight = std::min(g.areas[ring.faces[s]], cap);
    around += weight * g.normals[ring.faces[s]];
    area += weight;
  }
  const double norm = around.norm();
  return norm > kRingAgreement * area ? g.normals[f].dot(around) / norm : 1.0;
}

// Whether turned face f has a side of its own (the rule above): it is not squeezed, and its
// ring's faces within kOwnSideAngle of it that are not turned weigh the ring's median face area.
// A turn past kSideTurn is a fold's whatever its side.
bool has_own_side(const FaceRing& ring, const FaceGeometry& g, const std::vector<double>& turns,
                  std::size_t f) {
  if (!(turns[f] > kSideTurnCos)) return false;
  const double median = ring_median_area(ring, g, f);
  if (g.areas[f] < kSqueezedArea * median) return false;
  double own_side = 0.0;
  for (uint32_t s = ring.offsets[f]; s < ring.offsets[f + 1]; ++s) {
    const uint32_t h = ring.faces[s];
    if (turns[h] >= 0.0 && g.normals[h].dot(g.normals[f]) > kOwnSideCos) own_side += g.areas[h];
  }
  return own_side > 0.0 && own_side >= median;
}

// Marks the folded faces of the mesh whose geometry `g` holds; returns their number. Two Jacobi
// passes: the turned faces, then those of them without a side of their own.
std::size_t mark_folded_faces(const FaceRing& ring, const FaceGeometry& g, int threads,
                              std::vector<double>& turns, std::vector<uint8_t>& folded) {
  turns.resize(g.normals.size());
  folded.resize(g.normals.size());
  parallel_for(turns.size(), threads, [&](std::size_t f) { turns[f] = turn_from_ring(ring, g, f); });
  auto turned = [&](std::size_t f) { return turns[f] < 0.0; };
  parallel_for(folded.size(), threads,
               [&](std::size_t f) { folded[f] = turned(f) && !has_own_side(ring, g, turns, f); });
  return static_cast<std::size_t>(std::count(folded.begin(), folded.end(), uint8_t{1}));
}

// The unfolding move of a vertex of a folded face: towards the centroid of its 1-ring, along
// the directions that none of its unfolded faces' planes holds. Those are the directions that
// carry less than kHeldShare of the tensor sum_f n_f n_f^T / count over those faces: the tangent
// plane on a smooth surface, the crease line on a crease, none at a corner, so that the move
// never cuts into a feature. It counts faces rather than area, since a fold squeezes faces to
// slivers (by area, an edge vertex of the corpus cube at sigma 0.2 was pulled 0.05 off its
// crease); the folded faces themselves are left out, their planes being the noise's.
constexpr double kHeldShare = 0.2;

Vec3 unfolding_move(const TriMesh& mesh, const Adjacency& adj, const FaceGeometry& g,
                    const std::vector<uint8_t>& folded, std::size_t v) {
  Eigen::Matrix3d tensor = Eigen::Matrix3d::Zero();
  int unfolded = 0;
  for (uint32_t s = adj.face_offsets[v]; s < adj.face_offsets[v + 1]; ++s) {
    const uint32_t f = adj.face_ids[s];
    if (folded[f]) continue;
    tensor.noalias() += g.normals[f] * g.normals[f].transpose();
    ++unfolded;
  }
  if (unfolded == 0) return Vec3::Zero();
  const uint32_t b = adj.neighbor_offsets[v], e = adj.neighbor_offsets[v + 1];
  Vec3 centroid = Vec3::Zero();
  for (uint32_t s = b; s < e; ++s) centroid += mesh.positions[adj.neighbors[s]];
  Vec3 move = centroid / static_cast<double>(e - b) - mesh.positions[v];
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
  solver.computeDirect(tensor / static_cast<double>(unfolded));
  for (int k = 0; k < 3; ++k) {
    const Vec3 direction = solver.eigenvectors().col(k);
    if (solver.eigenvalues()(k) > kHeldShare) move -= direction.dot(move) * direction;
  }
  return move;
}

}  // namespace

// Each free vertex of a folded face moves by its unfolding move, in Jacobi passes. The move is
// along the surface: the folded faces' normals come right while the distance to the surface
// stays as it was.
void unfold_faces(const Adjacency& adj, const FaceRing& ring, int threads, FaceGeometry& g, TriMesh& mesh) {
  std::vector<double> turns;
  std::vector<uint8_t> folded;
  std::vector<Vec3> next;
  for (int pass = 0; pass < kUnfoldPasses; ++pass) {
    compute_face_geometry(mesh, threads, g);
    if (mark_folded_faces(ring, g, threads, turns, folded) == 0) return;
    next = mesh.positions;
    parallel_for(mesh.vertex_count(), threads, [&](std::size_t v) {
      const auto first = adj.face_ids.begin() + adj.face_offsets[v],
                 last = adj.face_ids.begin() + adj.face_offsets[v + 1];
      if (!adj.fixed[v] && std::any_of(first, last, [&](uint32_t f) { return folded[f] != 0; }))
        next[v] = mesh.positions[v] + unfolding_move(mesh, adj, g, folded, v);
    });
    mesh.positions.swap(next);
  }
}

}  // namespace adaptive
}  // namespace md
