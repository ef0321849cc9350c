#pragma once
// Scalar 3-D helpers for the synthetic generator's generated values.
//
// Why not Eigen's operator*: on aarch64 Eigen's NEON packet multiply-add is
// an explicit fused multiply-add (vfmaq_f64), whatever -ffp-contract says, so
// Matrix3d * Matrix3d / * Vector3d round differently from x86-64 (SSE2 has no
// FMA) in the last bit, and a seed would give different bytes. These plain
// loops (built with -ffp-contract=off) round alike on both. Element-wise
// Eigen operations (+, -, scalar *) are exact IEEE operations and stay fine.
#include <cmath>

#include "objslam/core/geometry/se3.hpp"

namespace objslam::sim::synth::dm {

inline double dot(const Vec3& a, const Vec3& b) { return a(0) * b(0) + a(1) * b(1) + a(2) * b(2); }
inline double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }
inline Vec3 unit(const Vec3& a) {
  const double n = norm(a);
  return n > 0 ? Vec3(a(0) / n, a(1) / n, a(2) / n) : a;
}
inline Vec3 cross(const Vec3& a, const Vec3& b) {
  return Vec3(a(1) * b(2) - a(2) * b(1), a(2) * b(0) - a(0) * b(2), a(0) * b(1) - a(1) * b(0));
}
/// A v
inline Vec3 mul(const Mat3& A, const Vec3& v) {
  return Vec3(A(0, 0) * v(0) + A(0, 1) * v(1) + A(0, 2) * v(2), A(1, 0) * v(0) + A(1, 1) * v(1) + A(1, 2) * v(2),
              A(2, 0) * v(0) + A(2, 1) * v(1) + A(2, 2) * v(2));
}
/// A^T v
inline Vec3 tmul(const Mat3& A, const Vec3& v) {
  return Vec3(A(0, 0) * v(0) + A(1, 0) * v(1) + A(2, 0) * v(2), A(0, 1) * v(0) + A(1, 1) * v(1) + A(2, 1) * v(2),
              A(0, 2) * v(0) + A(1, 2) * v(1) + A(2, 2) * v(2));
}
/// A B
inline Mat3 mul(const Mat3& A, const Mat3& B) {
  Mat3 C;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) C(i, j) = A(i, 0) * B(0, j) + A(i, 1) * B(1, j) + A(i, 2) * B(2, j);
  return C;
}
/// A^T B
inline Mat3 tmul(const Mat3& A, const Mat3& B) {
  Mat3 C;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) C(i, j) = A(0, i) * B(0, j) + A(1, i) * B(1, j) + A(2, i) * B(2, j);
  return C;
}
inline Pose compose(const Pose& a, const Pose& b) {
  Pose o;
  o.R = mul(a.R, b.R);
  o.t = mul(a.R, b.t) + a.t;
  return o;
}
inline Pose inverse(const Pose& a) {
  Pose o;
  o.R = a.R.transpose();
  o.t = -tmul(a.R, a.t);
  return o;
}
inline Vec3 apply(const Pose& T, const Vec3& p) { return mul(T.R, p) + T.t; }
/// Nearest-ish rotation by Gram-Schmidt on the columns (for re-normalising
/// an integrated rotation that drifted by rounding only).
inline Mat3 orthonormalize(const Mat3& R) {
  const Vec3 x = unit(Vec3(R(0, 0), R(1, 0), R(2, 0)));
  Vec3 y(R(0, 1), R(1, 1), R(2, 1));
  y = unit(y - dot(x, y) * x);
  const Vec3 z = cross(x, y);
  Mat3 o;
  o.col(0) = x;
  o.col(1) = y;
  o.col(2) = z;
  return o;
}

}  // namespace objslam::sim::synth::dm
