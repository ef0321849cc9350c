#pragma once
// Robust kernels applied to a whitened residual r_w (squared norm e2 = |r_w|^2).
// cost = 0.5 ρ(e2);  weight w = ρ'(e2);  IRLS: r = sqrt(w) r_w, J = sqrt(w) J_w.
//   Huber (width k):  ρ = e2 (|r| <= k),  2k|r| - k^2 otherwise;   w = min(1, k/|r|)
//   Cauchy (width k): ρ = k^2 log(1 + e2/k^2);                     w = 1 / (1 + e2/k^2)
#include <cmath>

#include "objslam/core/factors/factor_params.hpp"

namespace objslam {

struct RobustValue {
  double cost = 0;    ///< 0.5 ρ(e2)
  double sqrt_w = 1;  ///< sqrt(ρ'(e2))
};

inline RobustValue robust_value(RobustKernel kernel, double width, double e2) {
  RobustValue v;
  if (!(e2 >= 0.0) || !std::isfinite(e2)) return RobustValue{0.0, 0.0};
  const double k = width > 0.0 ? width : 1.0;
  switch (kernel) {
    case RobustKernel::kNone:
      v.cost = 0.5 * e2;
      v.sqrt_w = 1.0;
      break;
    case RobustKernel::kHuber: {
      const double e = std::sqrt(e2);
      if (e <= k) {
        v.cost = 0.5 * e2;
        v.sqrt_w = 1.0;
      } else {
        v.cost = 0.5 * (2.0 * k * e - k * k);
        v.sqrt_w = std::sqrt(k / e);
      }
      break;
    }
    case RobustKernel::kCauchy: {
      const double k2 = k * k;
      v.cost = 0.5 * k2 * std::log1p(e2 / k2);
      v.sqrt_w = std::sqrt(1.0 / (1.0 + e2 / k2));
      break;
    }
  }
  return v;
}

/// The kernel at chi^2 e2 and an information weight w (the AR(1) weight of
/// correlated views): cost = w 0.5 ρ(e2), sqrt_w = sqrt(ρ'(e2) w), formed in
/// that order (eval_box's bits).
inline RobustValue weighted_robust_value(RobustKernel kernel, double width, double e2, double weight) {
  RobustValue v = robust_value(kernel, width, e2);
  if (weight != 1.0) {
    v.sqrt_w *= std::sqrt(weight);
    v.cost *= weight;
  }
  return v;
}

/// The kernel and weight applied to a whitened residual r of squared norm e2
/// and its two Jacobians (IRLS: each scaled by sqrt_w); returns the cost.
/// Shared by the depth observations (centroid_obs, depth_obs).
template <class R, class JX, class JQ>
double apply_weighted_kernel(RobustKernel kernel, double width, double e2, double weight, R* r, JX* J_x, JQ* J_q) {
  const RobustValue rv = weighted_robust_value(kernel, width, e2, weight);
  if (rv.sqrt_w != 1.0) {
    *r *= rv.sqrt_w;
    *J_x *= rv.sqrt_w;
    *J_q *= rv.sqrt_w;
  }
  return rv.cost;
}

}  // namespace objslam
