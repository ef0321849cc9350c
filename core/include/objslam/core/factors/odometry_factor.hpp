#pragma once
// Factor 1, odometry (paper Eq. (1)): x_j = x_i (+) u_ij,
//     r = sqrt_info * se3::local(T_i * u_ij, T_j)  in R^6 (rho, phi),
// with E = u_ij^-1 T_i^-1 T_j, r = (E.t, Log(E.R)) before whitening, and
// analytic Jacobians for right perturbations of T_i and T_j:
//   dr/d(rho_j, phi_j) = [E.R, 0; 0, Jr^-1(Log E.R)]
//   dr/d(rho_i, phi_i) = [-R_u^T, [E.t]x R_u^T + R_u^T [t_u]x; 0, -Jr^-1(Log E.R) E.R^T R_u^T]
#include "objslam/core/geometry/se3.hpp"
#include "objslam/core/status.hpp"

namespace objslam {

struct OdometryEval {
  Vec6 r = Vec6::Zero();
  Mat6 J_i = Mat6::Zero();
  Mat6 J_j = Mat6::Zero();
  double cost = 0;  ///< 0.5 |r|^2 (no robust kernel)
};

/// kInvalidInput for non-finite input or non-rotation matrices.
Status eval_odometry(const Pose& T_i, const Pose& T_j, const Pose& u_ij, const Mat6& sqrt_info, OdometryEval* out);

}  // namespace objslam
