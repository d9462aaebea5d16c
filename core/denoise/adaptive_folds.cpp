// The sides of folds below the range cutoff's floor (adaptive_folds.h).
#include "denoise/adaptive_folds.h"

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

}  // namespace adaptive
}  // namespace md
