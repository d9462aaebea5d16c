#include "mesh/adjacency.h"

#include <algorithm>

#include "util/parallel.h"

namespace md {

namespace {

// Vertex -> faces and the corner v is in each, count then fill.
void build_vertex_faces(const TriMesh& mesh, Adjacency& adj) {
  const std::size_t n = mesh.vertex_count();
  adj.face_offsets.assign(n + 1, 0);
  for (const Triangle& t : mesh.triangles)
    for (uint32_t v : t) ++adj.face_offsets[v + 1];
  for (std::size_t v = 0; v < n; ++v) adj.face_offsets[v + 1] += adj.face_offsets[v];
  adj.face_ids.resize(adj.face_offsets[n]);
  adj.face_corners.resize(adj.face_offsets[n]);
  std::vector<uint32_t> cursor(adj.face_offsets.begin(), adj.face_offsets.end() - 1);
  for (std::size_t f = 0; f < mesh.face_count(); ++f) {
    for (uint8_t corner = 0; corner < 3; ++corner) {
      const uint32_t slot = cursor[mesh.triangles[f][corner]]++;
      adj.face_ids[slot] = static_cast<uint32_t>(f);
      adj.face_corners[slot] = corner;
    }
  }
}

// Vertex -> neighbours: each face corner offers its two other vertices; a per-vertex sort and
// unique over that small span removes the duplicates (count), then the spans are copied to
// their offsets (fill). Both passes are per-vertex gathers, run on `threads`.
void build_vertex_neighbors(const TriMesh& mesh, int threads, Adjacency& adj) {
  const std::size_t n = mesh.vertex_count();
  std::vector<uint32_t> candidates(2 * adj.face_ids.size());
  std::vector<uint32_t> unique_count(n);
  parallel_for(n, threads, [&](std::size_t v) {
    const auto begin = candidates.begin() + 2 * adj.face_offsets[v];
    auto out = begin;
    for (uint32_t s = adj.face_offsets[v]; s < adj.face_offsets[v + 1]; ++s) {
      for (uint32_t u : mesh.triangles[adj.face_ids[s]])
        if (u != v) *out++ = u;  // not v itself: faces with repeated indices
    }
    std::sort(begin, out);
    unique_count[v] = static_cast<uint32_t>(std::unique(begin, out) - begin);
  });
  adj.neighbor_offsets.assign(n + 1, 0);
  for (std::size_t v = 0; v < n; ++v) adj.neighbor_offsets[v + 1] = adj.neighbor_offsets[v] + unique_count[v];
  adj.neighbors.resize(adj.neighbor_offsets[n]);
  parallel_for(n, threads, [&](std::size_t v) {
    std::copy_n(candidates.begin() + 2 * adj.face_offsets[v], unique_count[v],
                adj.neighbors.begin() + adj.neighbor_offsets[v]);
  });
}

// Faces per undirected edge: faces of v that contain neighbour u (a gather over v's faces).
void count_edge_faces(const TriMesh& mesh, int threads, Adjacency& adj) {
  adj.edge_face_count.resize(adj.neighbors.size());
  adj.fixed.resize(mesh.vertex_count());
  parallel_for(mesh.vertex_count(), threads, [&](std::size_t v) {
    adj.fixed[v] = 0;
    for (uint32_t s = adj.neighbor_offsets[v]; s < adj.neighbor_offsets[v + 1]; ++s) {
      const uint32_t u = adj.neighbors[s];
      uint32_t count = 0;
      for (uint32_t fs = adj.face_offsets[v]; fs < adj.face_offsets[v + 1]; ++fs) {
        const Triangle& t = mesh.triangles[adj.face_ids[fs]];
        if (t[0] == u || t[1] == u || t[2] == u) ++count;
      }
      adj.edge_face_count[s] = count;
      if (count != 2) adj.fixed[v] = 1;
    }
  });
}

}  // namespace

Adjacency build_adjacency(const TriMesh& mesh, int threads) {
  Adjacency adj;
  build_vertex_faces(mesh, adj);
  build_vertex_neighbors(mesh, threads, adj);
  count_edge_faces(mesh, threads, adj);
  return adj;
}

bool is_closed(const Adjacency& adj) {
  return std::all_of(adj.edge_face_count.begin(), adj.edge_face_count.end(),
                     [](uint32_t c) { return c == 2; });
}

}  // namespace md
