#pragma once
// Quadric landmarks (paper §III-A): an ellipsoid with pose Z = [R t; 0 1]
// (world <- quadric) and semi-axes s. Dual quadric
//     Q* = Z diag(s1^2, s2^2, s3^2, -1) Z^T.
// Tangent space (9-vector, order theta, t, s as in the paper's q = (θ, t, s)):
//     R <- R Exp(dtheta), t <- t + dt, s <- s + ds.
#include "objslam/core/geometry/se3.hpp"
#include "objslam/core/status.hpp"

namespace objslam {

struct Quadric {
  Mat3 R = Mat3::Identity();  ///< world <- quadric rotation
  Vec3 t = Vec3::Zero();      ///< centroid in the world
  Vec3 s = Vec3::Ones();      ///< semi-axis lengths (metres), > 0

  Pose pose() const { return Pose{R, t}; }
  bool allFinite() const { return R.allFinite() && t.allFinite() && s.allFinite(); }
  /// Valid as a landmark: finite, semi-axes positive and not absurd.
  bool valid() const;
  /// Dual quadric matrix Q* (4x4, symmetric).
  Mat4 dual() const;
  /// True when point p (world) is inside or on the ellipsoid.
  bool contains(const Vec3& p) const;
};

/// q (+) delta, see the tangent convention above.
Quadric retract(const Quadric& q, const Vec9& delta);

}  // namespace objslam
