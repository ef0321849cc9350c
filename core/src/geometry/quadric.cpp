// Quadric landmark helpers (paper §III-A). See quadric.hpp.
#include "objslam/core/geometry/quadric.hpp"

#include <cmath>

namespace objslam {

bool is_rotation(const Mat3& R) {
  if (!R.allFinite()) return false;
  const Mat3 E = R.transpose() * R - Mat3::Identity();
  if (E.cwiseAbs().maxCoeff() > kRotationTolerance) return false;
  return R.determinant() > 0.0;
}

bool Quadric::valid() const {
  if (!allFinite() || !is_rotation(R)) return false;
  for (int k = 0; k < 3; ++k) {
    if (!(s(k) >= kMinSemiAxis) || !(s(k) <= kMaxSemiAxis)) return false;
  }
  return true;
}

Mat4 Quadric::dual() const {
  // Z diag(s^2, -1) Z^T = [R S^2 R^T - t t^T, -t; -t^T, -1].
  const Mat3 E = R * s.cwiseAbs2().asDiagonal() * R.transpose();
  Mat4 Q;
  Q.topLeftCorner<3, 3>() = E - t * t.transpose();
  Q.topRightCorner<3, 1>() = -t;
  Q.bottomLeftCorner<1, 3>() = -t.transpose();
  Q(3, 3) = -1.0;
  return Q;
}

Mat4 Quadric::matrix() const {
  // Z^-T diag(1/s^2, -1) Z^-1 with Z^-1 = [R^T, -R^T t]:
  // [M, -M t; -t^T M, t^T M t - 1], M = R S^-2 R^T.
  const Vec3 inv2(1.0 / (s(0) * s(0)), 1.0 / (s(1) * s(1)), 1.0 / (s(2) * s(2)));
  const Mat3 M = R * inv2.asDiagonal() * R.transpose();
  Mat4 Q;
  Q.topLeftCorner<3, 3>() = M;
  Q.topRightCorner<3, 1>() = -(M * t);
  Q.bottomLeftCorner<1, 3>() = -(M * t).transpose();
  Q(3, 3) = t.dot(M * t) - 1.0;
  return Q;
}

bool Quadric::contains(const Vec3& p) const {
  const Vec3 l = R.transpose() * (p - t);
  if (is_box()) return std::fabs(l(0)) <= s(0) && std::fabs(l(1)) <= s(1) && std::fabs(l(2)) <= s(2);
  double e = 0.0;
  for (int k = 0; k < 3; ++k) e += (l(k) / s(k)) * (l(k) / s(k));
  return e <= 1.0;
}

void Quadric::bounds(Vec3* lo, Vec3* hi) const {
  // Support function of the ellipsoid along e_k: |S R^T e_k| = |row_k(R) S|
  // (of a box: the 1-norm, its farthest corner).
  for (int k = 0; k < 3; ++k) {
    const auto row = R.row(k).cwiseProduct(s.transpose());
    const double h = is_box() ? row.cwiseAbs().sum() : row.norm();
    if (lo) (*lo)(k) = t(k) - h;
    if (hi) (*hi)(k) = t(k) + h;
  }
}

Quadric retract(const Quadric& q, const Vec9& d) {
  Quadric o;
  o.shape = q.shape;
  o.R = q.R * so3::Exp(d.head<3>());
  o.t = q.t + d.segment<3>(3);
  o.s = q.s + d.tail<3>();
  return o;
}

Vec9 local(const Quadric& q0, const Quadric& q1) {
  Vec9 d;
  d.head<3>() = so3::Log(q0.R.transpose() * q1.R);
  d.segment<3>(3) = q1.t - q0.t;
  d.tail<3>() = q1.s - q0.s;
  return d;
}

void depth_range(const Pose& T_w_c, const Quadric& q, double* z_min, double* z_max) {
  // Camera z axis in the world is R_wc e_z; centre depth e_z^T R_wc^T (t - t_wc).
  const Vec3 ez_w = T_w_c.R.col(2);
  const double zc = ez_w.dot(q.t - T_w_c.t);
  const Vec3 sup = (q.R.transpose() * ez_w).cwiseProduct(q.s);
  const double h = q.is_box() ? sup.cwiseAbs().sum() : sup.norm();
  if (z_min) *z_min = zc - h;
  if (z_max) *z_max = zc + h;
}

}  // namespace objslam
