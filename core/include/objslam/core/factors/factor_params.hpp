#pragma once
// Constants of the factors (paper §III-A/B, Eq. (2)-(3)), with defaults in the
// paper's ranges. Every factor reads its constants from here.
#include <cstdint>

#include "objslam/core/types.hpp"

namespace objslam {

enum class RobustKernel : std::uint8_t { kNone, kHuber, kCauchy };

struct FactorParams {
  // --- bounding-box factor (Eq. (2)) -------------------------------------
  /// Pixel standard deviation of a measured box side: sigma_k =
  /// sqrt(sigma_px^2 + (sigma_rel * side)^2), side the measured box's width
  /// (x sides) or height (y sides). A detector's box error grows with the
  /// box (YOLO's localisation error is a fraction of the box, and so is the
  /// mismatch between an object's box and its ellipsoid's projected box), so
  /// a fixed pixel sigma over-weights large boxes: on fr2_desk's real YOLOv5
  /// boxes the residuals of the fitted landmarks scale with the box side.
  double sigma_px = 4.0;
  double sigma_rel = 0.05;
  /// A box residual whose whitened squared norm (before the kernel) exceeds
  /// this does not act on the camera pose in that solve iteration (it still
  /// refines the landmark): chi^2 with 4 dof at 0.999 is 18.5. An
  /// inconsistent observation is a front-end error, not pose error.
  double box_pose_gate_chi2 = 18.5;
  /// Robust kernel on the whitened 4-vector and its width (whitened units).
  RobustKernel box_kernel = RobustKernel::kHuber;
  double box_kernel_width = 2.0;
  /// A measured box side within this distance (px) of the image border is
  /// masked: the object may continue outside the image.
  double border_margin_px = 10.0;

  // --- size prior (Eq. (3)): Σ_s = k_s^2 diag(s_α)^2, k_s in (0.5, 2) -------
  double k_s = 0.5;
  /// With the orientation prior on, a vertical/horizontal class's height goes
  /// with the up axis (size_prior_target_up); false: all axes sorted.
  bool size_prior_up_axis = true;
  // --- centroid prior: Σ_t = k_t^2 diag(s_α)^2, k_t in (0.5, 2) -------------
  double k_t = 1.0;
  // --- depth centroid observation (centroid_obs.hpp): σ = k_c ρ_box --------
  /// 0 (the default) turns the factor off: depth then only gives the centroid
  /// prior. On the synthetic bench it trades map accuracy for drift
  /// correction (docs/SOLVER.md, "Depth centroid observations"): the
  /// visible-surface centroid is biased on large objects.
  double k_c = 0.0;
  // --- surface depth observation (depth_obs.hpp) ---------------------------
  /// σ² = (depth_sigma_z2 z²)² + (k_d ρ_box)²: k_d is the shape model's error
  /// as a fraction of the object's apparent size (ρ_box, the box's half
  /// diagonal at the measured depth); 0 turns the factor off. 0.1 with the
  /// surface gate below: every synthetic drift ratio with priors <= 0.6 and
  /// better maps (docs/SOLVER.md, "Surface depth observations", "The surface
  /// gate").
  double k_d = 0.1;
  /// The depth sensor's sigma at 1 m (m), growing with z² (Kinect-like
  /// structured light: 1.5-2 mm at 1 m per pixel); the synthetic scenes use
  /// 0.0015 per pixel. Per pixel, not divided by the patch's size: a real
  /// sensor's error is correlated across neighbouring pixels.
  double depth_sigma_z2 = 0.0025;
  /// Whether box landmarks (QuadricShape::kBox, once solved as boxes) take
  /// surface depth terms (the slab test's entry). On the synthetic bench
  /// (k_d = 0.1, the 30 tables of the drift and Table I runs) their IoU /
  /// centroid / size were 0.818 / 0.054 / 0.086 m with it, 0.800 / 0.055 /
  /// 0.103 m without (docs/SOLVER.md). A real table is a top on legs, its
  /// box centre's ray may pass under the top: false keeps them out.
  bool depth_obs_boxes = true;
  /// Gate on the predicted surface (> 0): the measured depth must lie within
  /// depth_gate_sigma σ of the depth λ at which the box centre's ray enters
  /// the landmark's estimate at that keyframe. <= 0: the older range gate
  /// (the landmark's whole depth range ± 3σ; docs/SOLVER.md).
  double depth_gate_sigma = 3.0;
  /// Surface depth terms only for landmarks whose size prior is in use (the
  /// class has a size in the table, use_size_prior is on and the run's prior
  /// mode includes size: System::size_prior_in_use): without one, a landmark
  /// trades its extent along the ray against the range, so the range anchors
  /// nothing. `--priors none` and `--priors orientation` take no terms.
  bool depth_obs_sized = true;
  // --- orientation prior: Σ_θ = diag(k_x^2, k_y^2, k_z^2) -------------------
  /// Tilt sigmas (rad), in (0, π/16): tilt is held.
  double k_x = 3.14159265358979323846 / 32.0;
  double k_y = 3.14159265358979323846 / 32.0;
  /// Yaw sigma (rad, rotation about world up), in (π/2, π): yaw is free.
  double k_z = 0.75 * 3.14159265358979323846;

  // --- odometry factor -----------------------------------------------------
  /// Default odometry sigmas per keyframe step: translation (m), rotation (rad).
  double odom_sigma_trans = 0.02;
  double odom_sigma_rot = 0.01;

  // --- which priors are used (ablations) -----------------------------------
  bool use_size_prior = true;
  bool use_orientation_prior = true;
  bool use_centroid_prior = true;
};

/// Diagonal sqrt information of an odometry step with isotropic sigmas
/// (rho first, then phi).
inline Mat6 odometry_sqrt_info(double sigma_trans, double sigma_rot) {
  Mat6 W = Mat6::Zero();
  for (int k = 0; k < 3; ++k) {
    W(k, k) = 1.0 / sigma_trans;
    W(3 + k, 3 + k) = 1.0 / sigma_rot;
  }
  return W;
}
/// The same for the default odometry noise.
inline Mat6 odometry_sqrt_info(const FactorParams& p) { return odometry_sqrt_info(p.odom_sigma_trans, p.odom_sigma_rot); }

}  // namespace objslam
