#pragma once
// Common result of the three quadric priors (paper Eq. (3)): whitened residual
// r = diag(1/sigma) r_raw, Jacobian w.r.t. the quadric tangent (dtheta, dt, ds),
// cost = 0.5 |r|^2 (no robust kernel).
#include "objslam/core/geometry/quadric.hpp"

namespace objslam {

struct Prior3Eval {
  Vec3 r = Vec3::Zero();
  Eigen::Matrix<double, 3, 9> J_q = Eigen::Matrix<double, 3, 9>::Zero();
  double cost = 0;
};

}  // namespace objslam
