// Dual conics and quadric projection (paper §III-A, Eq. (2)). See conic.hpp.
#include "objslam/core/geometry/conic.hpp"

#include <Eigen/LU>
#include <cmath>

namespace objslam {

namespace {

// Centre and shape from a dual conic already known to have C22 != 0.
void centre_shape(const Mat3& C, Vec2* c, Eigen::Matrix2d* A) {
  const Mat3 Cn = C / C(2, 2);
  (*c) << Cn(0, 2), Cn(1, 2);
  (*A) = (*c) * c->transpose() - Cn.topLeftCorner<2, 2>();
  const double b = 0.5 * ((*A)(0, 1) + (*A)(1, 0));
  (*A)(0, 1) = b;
  (*A)(1, 0) = b;
}

}  // namespace

Vec2 Ellipse2::point(double theta) const {
  const double l00 = std::sqrt(std::fmax(A(0, 0), 0.0));
  const double l10 = l00 > 0.0 ? A(1, 0) / l00 : 0.0;
  const double l11 = std::sqrt(std::fmax(A(1, 1) - l10 * l10, 0.0));
  const double ct = std::cos(theta), st = std::sin(theta);
  return Vec2(c(0) + l00 * ct, c(1) + l10 * ct + l11 * st);
}

bool Ellipse2::contains(const Vec2& x) const {
  // (x-c)^T A^-1 (x-c) <= 1  <=>  d dx^2 - 2 b dx dy + a dy^2 <= det(A).
  const double dx = x(0) - c(0), dy = x(1) - c(1);
  const double D = A(0, 0) * A(1, 1) - A(0, 1) * A(0, 1);
  return A(1, 1) * dx * dx - 2.0 * A(0, 1) * dx * dy + A(0, 0) * dy * dy <= D;
}

ConicKind classify_dual_conic(const Mat3& C) {
  if (!C.allFinite()) return ConicKind::kDegenerate;
  const double m = C.cwiseAbs().maxCoeff();
  if (m == 0.0) return ConicKind::kDegenerate;
  const Mat3 Cs = C / m;  // scale-free tests
  if (std::fabs(Cs.determinant()) <= 1e-14) return ConicKind::kDegenerate;
  // C22 = 0: the conic's dual has the line at infinity as a tangent (parabola).
  if (std::fabs(Cs(2, 2)) <= 1e-14) return ConicKind::kOther;
  Vec2 c;
  Eigen::Matrix2d A;
  centre_shape(Cs, &c, &A);
  const double D = A(0, 0) * A(1, 1) - A(0, 1) * A(0, 1);
  if (A(0, 0) > 0.0 && A(1, 1) > 0.0 && D > 0.0 && c.allFinite()) return ConicKind::kEllipse;
  return ConicKind::kOther;
}

Status dual_conic_to_ellipse(const Mat3& C, Ellipse2* e) {
  if (!C.allFinite()) return Status::kInvalidInput;
  if (classify_dual_conic(C) != ConicKind::kEllipse) return Status::kNotEllipse;
  const double m = C.cwiseAbs().maxCoeff();
  Ellipse2 out;
  centre_shape(C / m, &out.c, &out.A);
  if (!out.c.allFinite() || !out.A.allFinite()) return Status::kNotEllipse;
  if (e) *e = out;
  return Status::kOk;
}

Status dual_conic_bounds(const Mat3& C, Box* box) {
  Ellipse2 e;
  const Status st = dual_conic_to_ellipse(C, &e);
  if (st != Status::kOk) return st;
  const double hx = std::sqrt(e.A(0, 0)), hy = std::sqrt(e.A(1, 1));
  if (box) *box << e.c(0) - hx, e.c(1) - hy, e.c(0) + hx, e.c(1) + hy;
  return Status::kOk;
}

Mat3 ellipse_dual_conic(const Vec2& centre, double angle, const Vec2& radii) {
  Mat3 Z = Mat3::Identity();
  const double c = std::cos(angle), s = std::sin(angle);
  Z << c, -s, centre(0), s, c, centre(1), 0, 0, 1;
  const Vec3 d(radii(0) * radii(0), radii(1) * radii(1), -1.0);
  return Z * d.asDiagonal() * Z.transpose();
}

Eigen::Matrix<double, 3, 4> projection_matrix(const Pose& T_w_c, const Intrinsics& K) {
  const Pose T_cw = T_w_c.inverse();
  Eigen::Matrix<double, 3, 4> Rt;
  Rt.leftCols<3>() = T_cw.R;
  Rt.col(3) = T_cw.t;
  return K.K() * Rt;
}

bool intrinsics_valid(const Intrinsics& K) {
  return std::isfinite(K.fx) && std::isfinite(K.fy) && std::isfinite(K.cx) && std::isfinite(K.cy) && K.fx > 0.0 &&
         K.fy > 0.0 && K.width > 0 && K.height > 0;
}

Status check_projectable(const Pose& T_w_c, const Quadric& q, const Intrinsics& K) {
  if (!q.valid() || !T_w_c.allFinite() || !is_rotation(T_w_c.R) || !intrinsics_valid(K)) return Status::kInvalidInput;
  return check_projectable_validated(T_w_c, q, K);
}

Status check_projectable_validated(const Pose& T_w_c, const Quadric& q, const Intrinsics& K) {
  (void)K;
  if (q.contains(T_w_c.t)) return Status::kCameraInside;
  double z_min = 0, z_max = 0;
  depth_range(T_w_c, q, &z_min, &z_max);
  if (!(z_min > kMinDepth)) return Status::kBehindCamera;
  return Status::kOk;
}

Status project_quadric(const Pose& T_w_c, const Quadric& q, const Intrinsics& K, Mat3* C_dual) {
  const Status st = check_projectable(T_w_c, q, K);
  if (st != Status::kOk) return st;
  const Eigen::Matrix<double, 3, 4> P = projection_matrix(T_w_c, K);
  const Mat3 C = P * q.dual() * P.transpose();
  if (!C.allFinite()) return Status::kNotEllipse;
  if (C_dual) *C_dual = 0.5 * (C + C.transpose());
  return Status::kOk;
}

}  // namespace objslam
