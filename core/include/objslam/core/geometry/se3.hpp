#pragma once
// Rigid transforms. A Pose T_a_b maps points in frame b to frame a:
// p_a = R * p_b + t. Camera poses are T_w_c (world <- camera, camera looks
// along its +z, x right, y down).
//
// Tangent space (6-vector delta = (rho, phi), translation first): the
// retraction is a right perturbation
//     T (+) delta = T * X(delta),   X(delta) = [Exp(phi) rho; 0 1],
// i.e. R <- R Exp(phi), t <- t + R rho. Its inverse, the local coordinates
//     T1 (-) T0 = Loc(T0^-1 T1),    Loc(X) = (X.t, Log(X.R)),
// are what the odometry residual (factor 1, "residual in se(3)") uses. This
// decoupled chart is exact for a Lie group SO(3) x R^3 acting on the right and
// keeps every Jacobian closed-form.
#include "objslam/core/geometry/so3.hpp"

namespace objslam {

struct Pose {
  Mat3 R = Mat3::Identity();
  Vec3 t = Vec3::Zero();

  static Pose Identity() { return Pose{}; }
  Pose inverse() const {
    Pose o;
    o.R = R.transpose();
    o.t = -(o.R * t);
    return o;
  }
  Pose operator*(const Pose& b) const {
    Pose o;
    o.R = R * b.R;
    o.t = R * b.t + t;
    return o;
  }
  Vec3 operator*(const Vec3& p) const { return R * p + t; }
  Mat4 matrix() const {
    Mat4 m = Mat4::Identity();
    m.topLeftCorner<3, 3>() = R;
    m.topRightCorner<3, 1>() = t;
    return m;
  }
  bool allFinite() const { return R.allFinite() && t.allFinite(); }
};

namespace se3 {

inline Pose X(const Vec6& d) {
  Pose p;
  p.R = so3::Exp(d.tail<3>());
  p.t = d.head<3>();
  return p;
}

/// T (+) delta.
inline Pose retract(const Pose& T, const Vec6& d) {
  Pose o;
  o.R = T.R * so3::Exp(d.tail<3>());
  o.t = T.t + T.R * d.head<3>();
  return o;
}

/// Loc(X) = (X.t, Log(X.R)).
inline Vec6 loc(const Pose& X) {
  Vec6 d;
  d.head<3>() = X.t;
  d.tail<3>() = so3::Log(X.R);
  return d;
}

/// T1 (-) T0 such that retract(T0, local(T0, T1)) == T1.
inline Vec6 local(const Pose& T0, const Pose& T1) { return loc(T0.inverse() * T1); }

}  // namespace se3
}  // namespace objslam
