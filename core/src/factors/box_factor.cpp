// Factor 2, bounding box (paper Eq. (2)). See box_factor.hpp.
#include "objslam/core/factors/box_factor.hpp"

#include <cmath>

namespace objslam {

Vec4 box_side_sigma(const Box& measured, const FactorParams& p) {
  const double rel = std::isfinite(p.sigma_rel) && p.sigma_rel > 0.0 ? p.sigma_rel : 0.0;
  const double w = std::fabs(measured(2) - measured(0)), h = std::fabs(measured(3) - measured(1));
  const double sx = std::sqrt(p.sigma_px * p.sigma_px + rel * rel * w * w);
  const double sy = std::sqrt(p.sigma_px * p.sigma_px + rel * rel * h * h);
  return Vec4(sx, sy, sx, sy);
}

namespace {
inline Status eval_box_impl(const Pose& T_w_c, const Quadric& q, const Intrinsics& K, const Box& measured,
                            const BoxMask& mask, const FactorParams& p, BoxEval* out, double weight, bool validated) {
  if (!measured.allFinite() || !(p.sigma_px > 0.0) || !std::isfinite(p.sigma_px)) return Status::kInvalidInput;
  Box beta;
  Eigen::Matrix<double, 4, 6> Bx;
  Eigen::Matrix<double, 4, 9> Bq;
  const Status st = validated ? predict_box_validated(T_w_c, q, K, &beta, &Bx, &Bq)
                              : predict_box(T_w_c, q, K, &beta, &Bx, &Bq);
  if (st != Status::kOk) return st;
  const Vec4 sigma = box_side_sigma(measured, p);
  BoxEval o;
  o.predicted = beta;
  for (int k = 0; k < 4; ++k) {
    if (!mask.use[static_cast<std::size_t>(k)]) continue;
    const double inv_sigma = 1.0 / sigma(k);
    o.r(k) = (measured(k) - beta(k)) * inv_sigma;
    o.J_x.row(k) = -inv_sigma * Bx.row(k);
    o.J_q.row(k) = -inv_sigma * Bq.row(k);
  }
  o.chi2 = o.r.squaredNorm();
  const RobustValue rv = weighted_robust_value(p.box_kernel, p.box_kernel_width, o.chi2, weight);
  o.cost = rv.cost;
  const double sw = rv.sqrt_w;
  if (sw != 1.0) {  // inside the kernel's quadratic zone at weight 1, sw = 1 (x * 1.0 is x: skipped)
    o.r *= sw;
    o.J_x *= sw;
    o.J_q *= sw;
  }
  if (!o.r.allFinite() || !o.J_x.allFinite() || !o.J_q.allFinite() || !std::isfinite(o.cost)) {
    return Status::kNotEllipse;
  }
  if (out) *out = o;
  return Status::kOk;
}
}  // namespace

Status eval_box(const Pose& T_w_c, const Quadric& q, const Intrinsics& K, const Box& measured, const BoxMask& mask,
                const FactorParams& p, BoxEval* out, double weight) {
  return eval_box_impl(T_w_c, q, K, measured, mask, p, out, weight, false);
}

Status eval_box_validated(const Pose& T_w_c, const Quadric& q, const Intrinsics& K, const Box& measured,
                          const BoxMask& mask, const FactorParams& p, BoxEval* out, double weight) {
  return eval_box_impl(T_w_c, q, K, measured, mask, p, out, weight, true);
}

}  // namespace objslam
