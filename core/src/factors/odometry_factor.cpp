// Factor 1, odometry (paper Eq. (1)). See odometry_factor.hpp for the Jacobians.
#include "objslam/core/factors/odometry_factor.hpp"

#include "objslam/core/geometry/quadric.hpp"  // is_rotation

namespace objslam {

Status eval_odometry(const Pose& T_i, const Pose& T_j, const Pose& u_ij, const Mat6& sqrt_info, OdometryEval* out) {
  if (!T_i.allFinite() || !T_j.allFinite() || !u_ij.allFinite() || !sqrt_info.allFinite() || !is_rotation(T_i.R) ||
      !is_rotation(T_j.R) || !is_rotation(u_ij.R)) {
    return Status::kInvalidInput;
  }
  const Pose E = u_ij.inverse() * T_i.inverse() * T_j;
  const Vec6 r = se3::loc(E);
  const Mat3 JrI = so3::JrInv(r.tail<3>());
  const Mat3 RuT = u_ij.R.transpose();
  Mat6 Ji = Mat6::Zero(), Jj = Mat6::Zero();
  Ji.topLeftCorner<3, 3>() = -RuT;
  Ji.topRightCorner<3, 3>() = so3::hat(E.t) * RuT + RuT * so3::hat(u_ij.t);
  Ji.bottomRightCorner<3, 3>() = -JrI * E.R.transpose() * RuT;
  Jj.topLeftCorner<3, 3>() = E.R;
  Jj.bottomRightCorner<3, 3>() = JrI;
  OdometryEval o;
  o.r = sqrt_info * r;
  o.J_i = sqrt_info * Ji;
  o.J_j = sqrt_info * Jj;
  o.cost = 0.5 * o.r.squaredNorm();
  if (!o.r.allFinite() || !o.J_i.allFinite() || !o.J_j.allFinite() || !std::isfinite(o.cost)) {
    return Status::kInvalidInput;
  }
  if (out) *out = o;
  return Status::kOk;
}

}  // namespace objslam
