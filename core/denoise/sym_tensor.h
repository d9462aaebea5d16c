// A symmetric 3x3 tensor stored as its six distinct entries: 48 bytes per vertex instead of
// Eigen's 72, which is what the optimised iterations keep per vertex and read per edge (tensor
// smoothing reads every neighbour's tensor three times per iteration).
#pragma once

#include <Eigen/Core>

#include "mesh/tri_mesh.h"

namespace md {

using Mat3 = Eigen::Matrix3d;

// An aggregate without member initialisers: SymTensor{} is zero, and a default-initialised one
// (in an UnfilledVector) is left unwritten until a loop fills it.
struct SymTensor {
  double xx, yy, zz, xy, xz, yz;

  static SymTensor from(const Mat3& m) { return {m(0, 0), m(1, 1), m(2, 2), m(0, 1), m(0, 2), m(1, 2)}; }
  Mat3 full() const {
    Mat3 m;
    m << xx, xy, xz, xy, yy, yz, xz, yz, zz;
    return m;
  }
  Vec3 operator*(const Vec3& d) const {
    return {xx * d[0] + xy * d[1] + xz * d[2], xy * d[0] + yy * d[1] + yz * d[2],
            xz * d[0] + yz * d[1] + zz * d[2]};
  }
  SymTensor& operator+=(const SymTensor& o) {
    xx += o.xx, yy += o.yy, zz += o.zz, xy += o.xy, xz += o.xz, yz += o.yz;
    return *this;
  }
  friend SymTensor operator-(const SymTensor& a, const SymTensor& b) {
    return {a.xx - b.xx, a.yy - b.yy, a.zz - b.zz, a.xy - b.xy, a.xz - b.xz, a.yz - b.yz};
  }
  friend SymTensor operator*(double s, const SymTensor& a) {
    return {s * a.xx, s * a.yy, s * a.zz, s * a.xy, s * a.xz, s * a.yz};
  }
  friend SymTensor operator/(const SymTensor& a, double s) { return (1.0 / s) * a; }
};

// d^T A d, for either storage.
inline double quadratic_form(const SymTensor& a, const Vec3& d) {
  return a.xx * d[0] * d[0] + a.yy * d[1] * d[1] + a.zz * d[2] * d[2] +
         2.0 * (a.xy * d[0] * d[1] + a.xz * d[0] * d[2] + a.yz * d[1] * d[2]);
}
inline double quadratic_form(const Mat3& a, const Vec3& d) { return d.dot(a * d); }

inline void set_zero(SymTensor& a) { a = SymTensor{}; }
inline void set_zero(Mat3& a) { a.setZero(); }

}  // namespace md
