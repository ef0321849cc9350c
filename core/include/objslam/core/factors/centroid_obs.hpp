#pragma once
// Factor 6, depth centroid observation (ours; the paper uses depth only once,
// as the centroid prior of Eq. (3) in world coordinates at initialisation).
// At every keyframe where a box has depth, the centre of its depth-backed
// point m_c (camera frame, frontend::depth_centroid_distance) measures the
// landmark centre in that camera:
//     r = (R_c^T (t - t_c) - m_c) / σ,   σ = k_c · ρ_box,
// ρ_box the box's half diagonal back-projected at m_c's depth (the object's
// apparent size: the bias of a visible-surface centroid scales with it).
// Boxes are bearings only, so a drifting odometry's scale error is invisible
// to them (scaling the whole scene about any point keeps every box); this
// factor gives the poses metric range at every keyframe.
// Pose tangent (δt, φ) as se3::retract; quadric tangent (θ, t, s).
#include "objslam/core/factors/factor_params.hpp"
#include "objslam/core/geometry/box.hpp"
#include "objslam/core/geometry/quadric.hpp"

namespace objslam {

struct CentroidObsEval {
  Vec3 r = Vec3::Zero();                                          ///< whitened, after kernel and weight
  Eigen::Matrix<double, 3, 6> J_x = Eigen::Matrix<double, 3, 6>::Zero();  ///< w.r.t. the camera pose
  Eigen::Matrix<double, 3, 9> J_q = Eigen::Matrix<double, 3, 9>::Zero();  ///< w.r.t. the quadric
  double chi2 = 0;  ///< |r|^2 before kernel and weight
  double cost = 0;  ///< weight * 0.5 ρ(chi2), kernel FactorParams::box_kernel
};

/// σ of a centroid observation: k_c times the box's half diagonal at depth z.
double centroid_obs_sigma(const Box& box, double z, const Intrinsics& K, double k_c);

/// kInvalidInput for non-finite input or sigma <= 0. `weight` as eval_box's
/// (the AR(1) information weight of correlated views).
Status eval_centroid_obs(const Pose& T_w_c, const Quadric& q, const Vec3& m_c, double sigma, const FactorParams& p,
                         CentroidObsEval* out, double weight = 1.0);

}  // namespace objslam
