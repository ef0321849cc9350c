#pragma once
// Factor 7, surface depth observation (ours; the paper uses depth only once,
// as the centroid prior of Eq. (3)). Boxes (Eq. (2)) are bearings: scaling the
// whole scene about any point keeps every box, so a drifting odometry's scale
// error is invisible to them. The depth centroid observation (factor 6,
// centroid_obs.hpp) gives range at every keyframe but measures a visible
// surface pushed back by the class's half depth, biased on large and oblique
// objects. This factor compares like with like: the measured depth of the
// surface the box centre's ray meets, against the depth at which that ray
// enters the landmark (its first surface):
//     r = (λ(T_w_c, q) - z_meas) / σ,
// with the ray p_c(λ) = λ d, d = ((u_c - c_x)/f_x, (v_c - c_y)/f_y, 1) through
// the box centre (camera frame), so that λ is the z-depth, the depth image's
// value. z_meas is the median of the valid depth pixels of a small central
// patch of the box (frontend::box_center_depth).
//
// Ellipsoid (QuadricShape::kEllipsoid): in the quadric frame, normalised by
// the semi-axes, the ray is ã + λ b̃ (ã = S⁻¹Rᵀ(t_c - t), b̃ = S⁻¹RᵀR_c d) and
// meets the unit sphere where A λ² + 2 B λ + C = 0, A = b̃ᵀb̃, B = ãᵀb̃,
// C = ãᵀã - 1. With the closest approach λ* = -B/A and its squared normalised
// distance h² = ãᵀã - B²/A, the near root is λ = λ* - f(h²)/√A, f(x) = √(1-x).
// √(1-x) has an unbounded slope at the rim (x -> 1) and no value beyond it
// (the ray misses); so for x > x0 = 0.75 (the ray outside 87 % of the
// normalised radius) f continues along its tangent, f = 1.25 - x, down to
// 0 at x = 1.25, and is 0 beyond: the prediction becomes the closest-approach
// point λ*. Continuous, with bounded derivatives; near the rim the predicted
// surface lies up to 0.25/√A (a quarter of the semi-axis along the ray) in
// front of the ellipsoid's, where a box-centre ray of a landmark consistent
// with its box does not pass.
//
// Box (QuadricShape::kBox): the slab test's entry depth λ = max_k (c_k s_k -
// a_k)/b_k over the axes the ray is not parallel to (a, b un-normalised,
// c_k = -sign b_k: the face turned towards the camera). Where the ray misses
// the box this is still its entry into the last slab, continuous with the
// hit case.
//
// Jacobians: λ is an explicit function of (a, b, s), differentiated in closed
// form (depth_obs.cpp), then chained through ∂a/∂ρ = RᵀR_c, ∂b/∂φ = -RᵀR_c[d]×
// (pose, right perturbation as se3::retract), ∂a/∂θ = [a]×, ∂b/∂θ = [b]×,
// ∂a/∂t = -Rᵀ (quadric tangent θ, t, s as objslam::retract).
#include "objslam/core/factors/factor_params.hpp"
#include "objslam/core/geometry/box.hpp"
#include "objslam/core/geometry/quadric.hpp"

namespace objslam {

/// One surface depth measurement: the box centre's ray d (camera frame,
/// d.z() = 1), the measured z-depth of the surface on it, and its sigma.
struct DepthMeasurement {
  Vec3 ray = Vec3(0, 0, 1);
  double z = 0;      ///< m
  double sigma = 0;  ///< m
};

struct DepthObsEval {
  double r = 0;                                                    ///< whitened, after kernel and weight
  Eigen::Matrix<double, 1, 6> J_x = Eigen::Matrix<double, 1, 6>::Zero();  ///< w.r.t. the camera pose
  Eigen::Matrix<double, 1, 9> J_q = Eigen::Matrix<double, 1, 9>::Zero();  ///< w.r.t. the quadric
  double depth = 0;  ///< predicted λ (m)
  double chi2 = 0;   ///< r^2 before kernel and weight
  double cost = 0;   ///< weight * 0.5 ρ(chi2), kernel FactorParams::box_kernel
};

/// σ of a surface depth at z-depth z seen in `box`:
///     σ² = (depth_sigma_z2 · z²)² + (k_d · ρ_box)²,
/// the sensor's noise (Kinect-like, growing with z²) and the shape model's
/// error (a real object is not its ellipsoid or box: the difference scales
/// with its size, ρ_box the box's half diagonal back-projected at z).
double depth_obs_sigma(const Box& box, double z, const Intrinsics& K, double k_d, double depth_sigma_z2);

/// The predicted first-surface z-depth λ along `ray` (see above) with its
/// gradient w.r.t. the pose (6) and the quadric (9); kInvalidInput for
/// non-finite input, kBehindCamera when λ <= 0 (camera inside, or the
/// landmark behind).
Status predict_surface_depth(const Pose& T_w_c, const Quadric& q, const Vec3& ray, double* depth,
                             Eigen::Matrix<double, 1, 6>* J_x, Eigen::Matrix<double, 1, 9>* J_q);

/// Status as predict_surface_depth, kInvalidInput also for sigma <= 0.
/// `weight` as eval_box's (the AR(1) information weight of correlated views).
Status eval_depth_obs(const Pose& T_w_c, const Quadric& q, const DepthMeasurement& m, const FactorParams& p,
                      DepthObsEval* out, double weight = 1.0);

}  // namespace objslam
