#pragma once
// Factor 2, bounding box (paper Eq. (2)): measured box b_ij of quadric q_j in
// keyframe x_i,
//     r_w = (b_ij - β(x_i, q_j)) / σ_k,   masked sides set to 0 (rows of J too),
// σ_k per side from the measured box (box_side_sigma),
// robust kernel p.box_kernel of width p.box_kernel_width on |r_w|, then IRLS:
//     r = sqrt(w) r_w,  J = sqrt(w) dr_w/d(x, q),  cost = 0.5 ρ(|r_w|^2).
// β is predict_box (with truncation at the image border, exact Jacobians).
#include "objslam/core/factors/factor_params.hpp"
#include "objslam/core/factors/robust.hpp"
#include "objslam/core/geometry/box.hpp"

namespace objslam {

struct BoxEval {
  Vec4 r = Vec4::Zero();
  Eigen::Matrix<double, 4, 6> J_x = Eigen::Matrix<double, 4, 6>::Zero();  ///< w.r.t. T_w_c (rho, phi), right
  Eigen::Matrix<double, 4, 9> J_q = Eigen::Matrix<double, 4, 9>::Zero();  ///< w.r.t. (dtheta, dt, ds)
  double cost = 0;
  double chi2 = 0;              ///< |r_w|^2 before the kernel
  Box predicted = Box::Zero();  ///< β(x, q) (informative)
};

/// Per-side standard deviations of a measured box (FactorParams::sigma_px,
/// sigma_rel): sides (xmin, ymin, xmax, ymax) use the box width, height,
/// width, height.
Vec4 box_side_sigma(const Box& measured, const FactorParams& p);

/// On an invalid projection returns the status of predict_box and leaves *out
/// untouched (the solver drops the term for that iteration); never writes NaN.
/// kInvalidInput also for a non-finite measured box or sigma_px <= 0.
/// weight in (0, 1] scales the term's information (r and J by sqrt(weight),
/// cost by weight) after the kernel; chi2 stays the unweighted one, so the
/// kernel and the pose gate judge the box itself (the solver's correlation
/// weight, SolverParams::box_corr_angle_deg).
Status eval_box(const Pose& T_w_c, const Quadric& q, const Intrinsics& K, const Box& measured, const BoxMask& mask,
                const FactorParams& p, BoxEval* out, double weight = 1.0);
/// eval_box for a pose and quadric the caller has checked as
/// check_projectable_validated requires (geometry/conic.hpp): the same result.
Status eval_box_validated(const Pose& T_w_c, const Quadric& q, const Intrinsics& K, const Box& measured,
                          const BoxMask& mask, const FactorParams& p, BoxEval* out, double weight = 1.0);

}  // namespace objslam
