#include "eval/feature_accuracy.h"

#include <cmath>
#include <limits>

#include "mesh/interior_edges.h"

namespace md {

namespace {

double ratio(std::size_t a, std::size_t b) {
  return b == 0 ? std::numeric_limits<double>::quiet_NaN() : static_cast<double>(a) / static_cast<double>(b);
}

bool is_feature(FeatureClass c) { return c == FeatureClass::kCrease || c == FeatureClass::kCorner; }

void count(ClassScore& s, bool predicted, bool actual) {
  s.predicted += predicted;
  s.actual += actual;
  s.correct += predicted && actual;
}

}  // namespace

double ClassScore::precision() const { return ratio(correct, predicted); }
double ClassScore::recall() const { return ratio(correct, actual); }
double ClassScore::f1() const {
  const double p = precision(), r = recall();
  if (std::isnan(p) || std::isnan(r)) return std::numeric_limits<double>::quiet_NaN();
  return p + r > 0 ? 2 * p * r / (p + r) : 0.0;
}

FeatureAccuracy feature_accuracy(const std::vector<FeatureClass>& predicted,
                                 const std::vector<FeatureClass>& reference) {
  FeatureAccuracy a;
  for (std::size_t v = 0; v < predicted.size() && v < reference.size(); ++v) {
    count(a.crease, predicted[v] == FeatureClass::kCrease, reference[v] == FeatureClass::kCrease);
    count(a.corner, predicted[v] == FeatureClass::kCorner, reference[v] == FeatureClass::kCorner);
    count(a.feature, is_feature(predicted[v]), is_feature(reference[v]));
  }
  return a;
}

std::vector<FeatureClass> dihedral_classes(const TriMesh& clean, double threshold_deg) {
  const Adjacency adj = build_adjacency(clean);
  const std::vector<Vec3> normals = face_normals(clean);
  const double cos_threshold = std::cos(threshold_deg * M_PI / 180.0);
  std::vector<uint32_t> feature_edges(clean.vertex_count(), 0);
  for_each_interior_edge(clean, adj, [&](uint32_t i, uint32_t j, uint32_t f0, uint32_t f1) {
    if (normals[f0].dot(normals[f1]) < cos_threshold) {
      ++feature_edges[i];
      ++feature_edges[j];
    }
  });
  std::vector<FeatureClass> classes(clean.vertex_count(), FeatureClass::kSurface);
  for (std::size_t v = 0; v < classes.size(); ++v)
    if (feature_edges[v] > 0)
      classes[v] = feature_edges[v] >= 3 ? FeatureClass::kCorner : FeatureClass::kCrease;
  return classes;
}

}  // namespace md
