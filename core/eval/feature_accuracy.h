// How well a per-vertex feature classification (the _FEATURE_CLASS a method writes) finds the
// features of a reference classification: precision, recall and F1 for creases, for corners,
// and for either ("feature": a crease taken for a corner still counts there). Vertices of class
// none count as surface.
#pragma once

#include <cstddef>
#include <vector>

#include "mesh/tri_mesh.h"
#include "mesh/vertex_saliency.h"

namespace md {

struct ClassScore {
  std::size_t predicted = 0, actual = 0, correct = 0;  // vertices given the class, having it, both
  double precision() const;                            // NaN when none was given it
  double recall() const;                               // NaN when none has it
  double f1() const;                                   // NaN when either is
};

struct FeatureAccuracy {
  ClassScore crease, corner, feature;
};

// `predicted` against `reference`, vertex by vertex (the same count).
FeatureAccuracy feature_accuracy(const std::vector<FeatureClass>& predicted,
                                 const std::vector<FeatureClass>& reference);

// A clean mesh's own features from its dihedral angles: a vertex on one or two interior edges
// bent by more than `threshold_deg` is a crease vertex, on three or more a corner.
std::vector<FeatureClass> dihedral_classes(const TriMesh& clean, double threshold_deg);

}  // namespace md
