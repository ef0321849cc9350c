// Factor 6, depth centroid observation. See centroid_obs.hpp.
#include "objslam/core/factors/centroid_obs.hpp"

#include <cmath>

#include "objslam/core/factors/robust.hpp"
#include "objslam/core/geometry/so3.hpp"

namespace objslam {

double centroid_obs_sigma(const Box& box, double z, const Intrinsics& K, double k_c) {
  return scaled_box_radius(box, z, K, k_c);
}

Status eval_centroid_obs(const Pose& T_w_c, const Quadric& q, const Vec3& m_c, double sigma, const FactorParams& p,
                         CentroidObsEval* out, double weight) {
  if (!m_c.allFinite() || !(sigma > 0.0) || !std::isfinite(sigma) || !q.allFinite() || !T_w_c.allFinite())
    return Status::kInvalidInput;
  const Mat3 Rt = T_w_c.R.transpose();
  const Vec3 pc = Rt * (q.t - T_w_c.t);
  const double inv = 1.0 / sigma;
  CentroidObsEval o;
  o.r = (pc - m_c) * inv;
  // d pc / d δt = -I, d pc / d φ = [pc]x (right perturbation), d pc / d t = R_c^T.
  o.J_x.block<3, 3>(0, 0) = -inv * Mat3::Identity();
  o.J_x.block<3, 3>(0, 3) = inv * so3::hat(pc);
  o.J_q.block<3, 3>(0, 3) = inv * Rt;
  o.chi2 = o.r.squaredNorm();
  o.cost = apply_weighted_kernel(p.box_kernel, p.box_kernel_width, o.chi2, weight, &o.r, &o.J_x, &o.J_q);
  if (!o.r.allFinite() || !std::isfinite(o.cost)) return Status::kInvalidInput;
  if (out) *out = o;
  return Status::kOk;
}

}  // namespace objslam
