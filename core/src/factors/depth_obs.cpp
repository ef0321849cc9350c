// Factor 7, surface depth observation. See depth_obs.hpp for the model.
#include "objslam/core/factors/depth_obs.hpp"

#include <cmath>

#include "objslam/core/factors/robust.hpp"
#include "objslam/core/geometry/so3.hpp"

namespace objslam {

namespace {

/// The tangent continuation of √(1-x) beyond x0 (depth_obs.hpp): value and slope.
constexpr double kRimX0 = 0.75;

inline void rim_profile(double x, double* f, double* fp) {
  if (x <= kRimX0) {
    *f = std::sqrt(1.0 - x);
    *fp = -0.5 / *f;
  } else if (x < kRimX0 + 2.0 * (1.0 - kRimX0)) {
    // f(x0) + f'(x0) (x - x0) with f(x0) = √(1-x0) = 0.5, f'(x0) = -1/(2 √(1-x0)) = -1.
    *f = std::sqrt(1.0 - kRimX0) - (x - kRimX0) / (2.0 * std::sqrt(1.0 - kRimX0));
    *fp = -1.0 / (2.0 * std::sqrt(1.0 - kRimX0));
  } else {
    *f = 0.0;  // the closest-approach point
    *fp = 0.0;
  }
}

}  // namespace

double depth_obs_sigma(const Box& box, double z, const Intrinsics& K, double k_d, double depth_sigma_z2) {
  const double shape = scaled_box_radius(box, z, K, k_d);
  const double sensor = depth_sigma_z2 * z * z;
  return std::sqrt(sensor * sensor + shape * shape);
}

Status predict_surface_depth(const Pose& T_w_c, const Quadric& q, const Vec3& ray, double* depth,
                             Eigen::Matrix<double, 1, 6>* J_x, Eigen::Matrix<double, 1, 9>* J_q) {
  if (!T_w_c.allFinite() || !q.allFinite() || !ray.allFinite() || !(ray.norm() > 0.0) || !(q.s.minCoeff() > 0.0))
    return Status::kInvalidInput;
  const Mat3 Rt = q.R.transpose();
  const Mat3 M = Rt * T_w_c.R;       // ∂a/∂ρ; ∂b/∂φ = -M [d]x
  const Vec3 a = Rt * (T_w_c.t - q.t);  // camera centre, quadric frame
  const Vec3 b = M * ray;              // ray direction, quadric frame
  double lambda = 0;
  Vec3 g_a = Vec3::Zero(), g_b = Vec3::Zero(), g_s = Vec3::Zero();  // ∂λ/∂a, ∂λ/∂b, ∂λ/∂s
  if (q.is_box()) {
    // Slab test: the entry depth is the largest near-face parameter.
    const double eps = 1e-12 * b.norm();
    int k_in = -1;
    double c_in = 0;
    for (int k = 0; k < 3; ++k) {
      if (!(std::fabs(b(k)) > eps)) continue;  // parallel to this slab: it does not bound the entry
      const double c = b(k) > 0 ? -1.0 : 1.0;
      const double t = (c * q.s(k) - a(k)) / b(k);
      if (k_in < 0 || t > lambda) {
        lambda = t;
        k_in = k;
        c_in = c;
      }
    }
    if (k_in < 0) return Status::kInvalidInput;
    g_a(k_in) = -1.0 / b(k_in);
    g_b(k_in) = -lambda / b(k_in);
    g_s(k_in) = c_in / b(k_in);
  } else {
    const Vec3 is = q.s.cwiseInverse();
    const Vec3 at = a.cwiseProduct(is), bt = b.cwiseProduct(is);
    const double A = bt.dot(bt), B = at.dot(bt), aa = at.dot(at);
    const double x = aa - B * B / A;  // squared normalised distance of the closest approach
    double f = 0, fp = 0;
    rim_profile(x, &f, &fp);
    const double sA = std::sqrt(A);
    lambda = -B / A - f / sA;
    // λ(A, B, x(A, B, ã)): dλ = cA dA + cB dB + cx dx, with
    // dx = 2 ãᵀdã - 2 (B/A) dB + (B²/A²) dA, dA = 2 b̃ᵀdb̃, dB = b̃ᵀdã + ãᵀdb̃.
    const double cx = -fp / sA;
    const double cB = -1.0 / A - 2.0 * cx * B / A;
    const double cA = B / (A * A) + 0.5 * f / (A * sA) + cx * B * B / (A * A);
    const Vec3 g_at = cB * bt + 2.0 * cx * at;
    const Vec3 g_bt = cB * at + 2.0 * cA * bt;
    g_a = g_at.cwiseProduct(is);
    g_b = g_bt.cwiseProduct(is);
    // ã_k = a_k / s_k, b̃_k = b_k / s_k.
    g_s = -(g_at.cwiseProduct(at) + g_bt.cwiseProduct(bt)).cwiseProduct(is);
  }
  if (!std::isfinite(lambda) || !g_a.allFinite() || !g_b.allFinite() || !g_s.allFinite())
    return Status::kInvalidInput;
  if (!(lambda > 0.0)) return Status::kBehindCamera;
  if (depth) *depth = lambda;
  if (J_x) {
    J_x->block<1, 3>(0, 0) = g_a.transpose() * M;
    J_x->block<1, 3>(0, 3) = -(g_b.transpose() * M) * so3::hat(ray);
  }
  if (J_q) {
    J_q->block<1, 3>(0, 0) = g_a.transpose() * so3::hat(a) + g_b.transpose() * so3::hat(b);
    J_q->block<1, 3>(0, 3) = -g_a.transpose() * Rt;
    J_q->block<1, 3>(0, 6) = g_s.transpose();
  }
  return Status::kOk;
}

Status eval_depth_obs(const Pose& T_w_c, const Quadric& q, const DepthMeasurement& m, const FactorParams& p,
                      DepthObsEval* out, double weight) {
  if (!std::isfinite(m.z) || !(m.sigma > 0.0) || !std::isfinite(m.sigma)) return Status::kInvalidInput;
  DepthObsEval o;
  const Status s = predict_surface_depth(T_w_c, q, m.ray, &o.depth, &o.J_x, &o.J_q);
  if (s != Status::kOk) return s;
  const double inv = 1.0 / m.sigma;
  o.r = (o.depth - m.z) * inv;
  o.J_x *= inv;
  o.J_q *= inv;
  o.chi2 = o.r * o.r;
  o.cost = apply_weighted_kernel(p.box_kernel, p.box_kernel_width, o.chi2, weight, &o.r, &o.J_x, &o.J_q);
  if (!std::isfinite(o.r) || !std::isfinite(o.cost) || !o.J_x.allFinite() || !o.J_q.allFinite())
    return Status::kInvalidInput;
  if (out) *out = o;
  return Status::kOk;
}

}  // namespace objslam
