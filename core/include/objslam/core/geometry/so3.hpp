#pragma once
// SO(3) helpers: hat, Exp, Log and the right Jacobians, fixed-size, no heap.
// Conventions (used everywhere in objslam):
//  * rotation vectors phi are so(3) coordinates, Exp(phi) = I + sin|phi|/|phi| [phi]x + ...
//  * perturbations are applied on the right: R (+) dphi = R * Exp(dphi).
//  * Jr(phi): right Jacobian, Exp(phi + d) ~= Exp(phi) Exp(Jr(phi) d).
#include <Eigen/LU>  // Matrix::inverse() in normalize()
#include <cmath>

#include "objslam/core/types.hpp"

namespace objslam::so3 {

inline Mat3 hat(const Vec3& w) {
  Mat3 m;
  m << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return m;
}

inline Vec3 vee(const Mat3& m) { return Vec3(m(2, 1), m(0, 2), m(1, 0)); }

inline Mat3 Exp(const Vec3& phi) {
  const double th2 = phi.squaredNorm();
  const Mat3 W = hat(phi);
  if (th2 < 1e-12) {
    // Second-order Taylor expansion: exact to double precision for tiny angles.
    return Mat3::Identity() + W + 0.5 * W * W;
  }
  const double th = std::sqrt(th2);
  return Mat3::Identity() + (std::sin(th) / th) * W + ((1.0 - std::cos(th)) / th2) * W * W;
}

/// Log: rotation matrix -> rotation vector with |phi| <= pi.
inline Vec3 Log(const Mat3& R) {
  const double tr = R.trace();
  const double c = std::fmin(1.0, std::fmax(-1.0, 0.5 * (tr - 1.0)));
  const double th = std::acos(c);
  if (th < 1e-6) {
    // R ~ I + W: first order, plus the symmetric correction.
    return 0.5 * Vec3(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
  }
  if (M_PI - th < 1e-6) {
    // Near pi: take the axis from the diagonal of (R + I)/2 = a a^T.
    const Mat3 B = 0.5 * (R + Mat3::Identity());
    int k = 0;
    if (B(1, 1) > B(k, k)) k = 1;
    if (B(2, 2) > B(k, k)) k = 2;
    Vec3 a = B.col(k) / std::sqrt(std::fmax(B(k, k), 1e-300));
    a.normalize();
    // Fix the sign with the (small) antisymmetric part.
    const Vec3 s(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
    if (s.dot(a) < 0) a = -a;
    return th * a;
  }
  const Vec3 s(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
  return (th / (2.0 * std::sin(th))) * s;
}

/// Right Jacobian of SO(3).
inline Mat3 Jr(const Vec3& phi) {
  const double th2 = phi.squaredNorm();
  const Mat3 W = hat(phi);
  if (th2 < 1e-10) return Mat3::Identity() - 0.5 * W + (1.0 / 6.0) * W * W;
  const double th = std::sqrt(th2);
  return Mat3::Identity() - ((1.0 - std::cos(th)) / th2) * W + ((th - std::sin(th)) / (th2 * th)) * W * W;
}

/// Inverse of the right Jacobian of SO(3).
inline Mat3 JrInv(const Vec3& phi) {
  const double th2 = phi.squaredNorm();
  const Mat3 W = hat(phi);
  if (th2 < 1e-10) return Mat3::Identity() + 0.5 * W + (1.0 / 12.0) * W * W;
  const double th = std::sqrt(th2);
  const double c = (1.0 / th2) - (1.0 + std::cos(th)) / (2.0 * th * std::sin(th));
  return Mat3::Identity() + 0.5 * W + c * W * W;
}

/// Nearest rotation (polar decomposition via SVD-free Gram-Schmidt is not
/// enough for badly drifted matrices; this uses a few Newton iterations).
inline Mat3 normalize(const Mat3& R) {
  Mat3 X = R;
  for (int i = 0; i < 3; ++i) X = 0.5 * (X + X.inverse().transpose());
  return X;
}

}  // namespace objslam::so3
