#include "denoise/face_ops.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "util/parallel.h"

namespace md {

void compute_face_geometry(const TriMesh& mesh, int threads, FaceGeometry& g) {
  const std::size_t m = mesh.face_count();
  g.centroids.resize(m);
  g.normals.resize(m);
  g.areas.resize(m);
  parallel_for(m, threads, [&](std::size_t f) {
    const Triangle& t = mesh.triangles[f];
    const Vec3 &a = mesh.positions[t[0]], &b = mesh.positions[t[1]], &c = mesh.positions[t[2]];
    const Vec3 cross = (b - a).cross(c - a);
    const double len = cross.norm();
    g.centroids[f] = (a + b + c) / 3.0;
    g.areas[f] = 0.5 * len;
    g.normals[f] = len > 0.0 ? Vec3(cross / len) : Vec3::Zero();
  });
}

FaceRing build_face_ring(const TriMesh& mesh, const Adjacency& adj) {
  FaceRing ring;
  const std::size_t m = mesh.face_count();
  ring.offsets.assign(m + 1, 0);
  std::vector<uint32_t> scratch;
  // Two passes (count, then fill) over the same per-face sorted unique union of vertex rings.
  for (int pass = 0; pass < 2; ++pass) {
    for (std::size_t f = 0; f < m; ++f) {
      scratch.clear();
      for (uint32_t v : mesh.triangles[f])
        for (uint32_t s = adj.face_offsets[v]; s < adj.face_offsets[v + 1]; ++s)
          if (adj.face_ids[s] != f) scratch.push_back(adj.face_ids[s]);
      std::sort(scratch.begin(), scratch.end());
      scratch.erase(std::unique(scratch.begin(), scratch.end()), scratch.end());
      if (pass == 0) {
        ring.offsets[f + 1] = ring.offsets[f] + static_cast<uint32_t>(scratch.size());
      } else {
        std::copy(scratch.begin(), scratch.end(), ring.faces.begin() + ring.offsets[f]);
      }
    }
    if (pass == 0) ring.faces.resize(ring.offsets[m]);
  }
  ring.twins.resize(ring.faces.size());
  for (std::size_t f = 0; f < m; ++f) {
    for (uint32_t s = ring.offsets[f]; s < ring.offsets[f + 1]; ++s) {
      const uint32_t h = ring.faces[s];
      const auto first = ring.faces.begin() + ring.offsets[h],
                 last = ring.faces.begin() + ring.offsets[h + 1];
      ring.twins[s] =
          static_cast<uint32_t>(std::lower_bound(first, last, static_cast<uint32_t>(f)) - ring.faces.begin());
    }
  }
  return ring;
}

double mean_adjacent_centroid_distance(const TriMesh& mesh, const FaceRing& ring, const FaceGeometry& g) {
  double sum = 0.0;
  std::size_t count = 0;
  for (std::size_t f = 0; f < mesh.face_count(); ++f) {
    const Triangle& a = mesh.triangles[f];
    for (uint32_t s = ring.offsets[f]; s < ring.offsets[f + 1]; ++s) {
      const Triangle& b = mesh.triangles[ring.faces[s]];
      int shared = 0;
      for (uint32_t u : a) shared += (u == b[0] || u == b[1] || u == b[2]);
      if (shared == 2) {
        sum += (g.centroids[f] - g.centroids[ring.faces[s]]).norm();
        ++count;
      }
    }
  }
  return count ? sum / static_cast<double>(count) : 1.0;
}

void ring_agreement(const FaceRing& ring, const std::vector<Vec3>& normals, double max_distance, int threads,
                    std::vector<double>& agreement) {
  const double max_sq = max_distance * max_distance;
  agreement.resize(normals.size());
  parallel_for(normals.size(), threads, [&](std::size_t f) {
    const uint32_t first = ring.offsets[f], last = ring.offsets[f + 1];
    const auto within = std::count_if(ring.faces.begin() + first, ring.faces.begin() + last, [&](uint32_t h) {
      return (normals[f] - normals[h]).squaredNorm() <= max_sq;
    });
    agreement[f] = last > first ? static_cast<double>(within) / static_cast<double>(last - first) : 0.0;
  });
}

void mark_faces_on_plane(const std::vector<double>& agreement, double min_share, int threads,
                         std::vector<uint8_t>& on_plane) {
  on_plane.resize(agreement.size());
  parallel_for(agreement.size(), threads, [&](std::size_t f) { on_plane[f] = agreement[f] >= min_share; });
}

void bilateral_normal_pass(const FaceRing& ring, const FaceGeometry& g, const std::vector<Vec3>& guide,
                           const BilateralKernel& kernel, int threads, const std::vector<Vec3>& in,
                           std::vector<Vec3>& out, BilateralBuffers& buffers) {
  const double inv_c = 1.0 / (2.0 * kernel.sigma_c * kernel.sigma_c),
               inv_s = 1.0 / (2.0 * kernel.sigma_s * kernel.sigma_s);
  const double max_range_sq = kernel.max_normal_distance * kernel.max_normal_distance;  // inf: no cut
  const double plane_range_sq = kernel.plane_max_normal_distance * kernel.plane_max_normal_distance;
  const std::vector<uint8_t>* on_plane = kernel.on_plane;
  // Ws Wr as one exponential of the summed exponents: half the calls (which were 40 % of
  // adaptive's time), the same weight to a few units in the last place.
  auto pair_weight = [&](std::size_t f, uint32_t h) {
    const double range_sq = (guide[f] - guide[h]).squaredNorm();
    const bool plane_pair = on_plane && ((*on_plane)[f] || (*on_plane)[h]);
    if (range_sq > (plane_pair ? plane_range_sq : max_range_sq)) return 0.0;
    return std::exp(-((g.centroids[f] - g.centroids[h]).squaredNorm() * inv_c + range_sq * inv_s));
  };
  std::vector<Vec3>& area_normals = buffers.area_normals;  // area_g n_g: one gather per neighbour
  area_normals.resize(in.size());
  parallel_for(in.size(), threads, [&](std::size_t f) { area_normals[f] = g.areas[f] * in[f]; });
  std::vector<double>& weights = buffers.pair_weights;
  weights.resize(ring.faces.size());
  if (!ring.twins.empty()) {
    // Each pair once, by its lower face, into its slot in both rings: the only writer of both.
    parallel_for(in.size(), threads, [&](std::size_t f) {
      for (uint32_t s = ring.offsets[f]; s < ring.offsets[f + 1]; ++s)
        if (ring.faces[s] > f) weights[s] = weights[ring.twins[s]] = pair_weight(f, ring.faces[s]);
    });
  } else {
    parallel_for(in.size(), threads, [&](std::size_t f) {
      for (uint32_t s = ring.offsets[f]; s < ring.offsets[f + 1]; ++s)
        weights[s] = pair_weight(f, ring.faces[s]);
    });
  }
  parallel_for(in.size(), threads, [&](std::size_t f) {
    Vec3 sum = area_normals[f];  // the face itself: distance 0, normal difference 0
    for (uint32_t s = ring.offsets[f]; s < ring.offsets[f + 1]; ++s)
      sum += weights[s] * area_normals[ring.faces[s]];
    const double len = sum.norm();
    out[f] = len > 0.0 ? Vec3(sum / len) : in[f];
  });
}

void vertex_update_from_normals(TriMesh& mesh, const Adjacency& adj, const std::vector<uint8_t>& held,
                                const std::vector<Vec3>& face_normals, int threads,
                                VertexUpdateBuffers& buffers) {
  std::vector<Vec4>& planes = buffers.planes;
  std::vector<Vec3>& next = buffers.next;
  planes.resize(mesh.face_count());
  next.resize(mesh.vertex_count());
  // n_f . (c_f - V_i) = d_f - n_f . V_i with d_f = n_f . c_f: each face's normal and offset side by
  // side, so that a vertex reads one 32-byte record per face, not a normal and a centroid apart.
  parallel_for(mesh.face_count(), threads, [&](std::size_t f) {
    const Triangle& t = mesh.triangles[f];
    const Vec3& n = face_normals[f];
    const Vec3 centroid = (mesh.positions[t[0]] + mesh.positions[t[1]] + mesh.positions[t[2]]) / 3.0;
    planes[f] = Vec4(n.x(), n.y(), n.z(), n.dot(centroid));
  });
  parallel_for(mesh.vertex_count(), threads, [&](std::size_t v) {
    const Vec3& p = mesh.positions[v];
    const uint32_t b = adj.face_offsets[v], e = adj.face_offsets[v + 1];
    if (held[v] || b == e) {
      next[v] = p;
      return;
    }
    Vec3 delta = Vec3::Zero();
    for (uint32_t s = b; s < e; ++s) {
      const Vec4& plane = planes[adj.face_ids[s]];
      const Vec3 n = plane.head<3>();
      delta += n * (plane.w() - n.dot(p));
    }
    next[v] = p + delta / static_cast<double>(e - b);
  });
  mesh.positions.swap(next);
}

FilterSetup prepare_filter(const TriMesh& mesh, int threads) {
  FilterSetup s;
  s.adj = build_adjacency(mesh, threads);
  s.ring = build_face_ring(mesh, s.adj);
  compute_face_geometry(mesh, threads, s.geometry);
  s.unit = mean_adjacent_centroid_distance(mesh, s.ring, s.geometry);
  return s;
}

DenoiseResult finish_result(TriMesh mesh, std::vector<double> convergence, double seconds) {
  DenoiseResult r;
  r.seconds = seconds;
  r.mesh = std::move(mesh);
  r.iterations_run = static_cast<int>(convergence.size());
  r.convergence = std::move(convergence);
  return r;
}

}  // namespace md

namespace md {
double mean_displacement(const std::vector<Vec3>& before, const std::vector<Vec3>& after) {
  double sum = 0.0;
  for (std::size_t i = 0; i < before.size(); ++i) sum += (after[i] - before[i]).norm();
  return before.empty() ? 0.0 : sum / static_cast<double>(before.size());
}
}  // namespace md
