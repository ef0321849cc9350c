#pragma once
// Parameters of the core solver (Gauss-Newton + Levenberg-Marquardt, Schur
// complement on the 9x9 landmark blocks, sliding window with marginalisation).
// Every default is documented; docs/SOLVER.md explains the choices.
#include <cstdint>

#include "objslam/core/capacity.hpp"

namespace objslam {

struct SolverParams {
  // --- iteration control -----------------------------------------------------
  /// LM iterations (linear solves, accepted or rejected) per optimize() call
  /// in online mode. Each accepted step re-linearises once.
  int max_iterations_online = 6;
  /// Same for batch mode.
  int max_iterations_batch = 50;
  /// Stop when an accepted step lowers the cost by less than this fraction.
  double relative_cost_tol = 1e-6;
  /// Stop when the largest tangent-space step component is below this.
  double step_tol = 1e-8;
  /// Stop after a rejected step whose model promised less than
  /// stall_factor * relative_cost_tol of the cost (0 = never). Such a step
  /// failed because the quadratic model is wrong at that scale, not because
  /// it was too long: in objslam-bench-solver 1.3 % of frames then spent
  /// four more rejected steps, the damping rising 60-fold while the predicted
  /// decrease (2-7e-6 of the cost) did not change, and were the p99 frames.
  double stall_factor = 10.0;

  // --- Levenberg-Marquardt damping (Nielsen's update) --------------------------
  /// Initial damping: H_ii <- H_ii + lambda * clamp(H_ii, min_diagonal, max_diagonal).
  double lambda_initial = 1e-4;
  double lambda_min = 1e-12;
  /// Damping above this ends the call (the step cannot make progress).
  double lambda_max = 1e12;
  double min_diagonal = 1e-6;
  double max_diagonal = 1e32;

  // --- gauge and weak priors -------------------------------------------------
  /// Gauge: prior on the first keyframe pose (around its initial value).
  double gauge_sigma_rot = 1e-4;    ///< rad
  double gauge_sigma_trans = 1e-4;  ///< m
  /// Weak default prior on a landmark block whose LLM prior is disabled
  /// (rotation / centroid / size), around the landmark's initial value. It
  /// keeps every 9x9 landmark block invertible.
  double weak_sigma_rot = 1.0;      ///< rad
  double weak_sigma_trans = 10.0;   ///< m
  double weak_sigma_size = 10.0;    ///< m
  /// A landmark whose (undamped) 9x9 information has a Cholesky pivot ratio
  /// max(L_ii^2)/min(L_ii^2) above this is reported as ill-conditioned.
  double ill_conditioned_ratio = 1e10;
  /// Eigenvalues below this fraction of the largest are dropped when a
  /// marginal prior is put into square-root form.
  double marginal_eig_floor = 1e-12;

  // --- landmark maturity ---------------------------------------------------------
  /// A landmark's box factors act on camera poses only once the landmark is
  /// constrained by its own measurements ("mature"): at least
  /// mature_min_observations box observations (10: with 5 the landmarks of
  /// sparse RGB-D scenes seen in 5-9 views bent their correct ground-truth
  /// trajectories, 3rscan-like IoU 0.43 -> 0.51 at 10), and either a centroid
  /// measurement from depth or a parallax of mature_min_parallax_deg between
  /// the rays from its observing cameras to its centroid. Before that it is
  /// solved with the poses held (a monocular landmark just created sits where
  /// its size prior put it: letting it move poses bends a correct trajectory
  /// towards that guess). Once mature it stays mature.
  int mature_min_observations = 10;
  double mature_min_parallax_deg = 8.0;
  /// A box landmark (QuadricShape::kBox) is solved as its inscribed
  /// ellipsoid until it is mature, then as the box: the ellipsoid settles
  /// its yaw first, where a box created at a wrong yaw stays in that local
  /// minimum (docs/GEOMETRY.md, "Box-shaped landmarks"). false: a box from
  /// its first observation.
  bool box_after_maturity = true;
  /// false: box factors never act on poses (mapping on a trusted trajectory).
  bool objects_act_on_poses = true;
  /// Box errors are correlated between views of a landmark from nearly the
  /// same direction. fr2_desk's real YOLOv5 boxes against landmarks fitted on
  /// the ground-truth poses: correlation 0.9 below 0.5 deg of change in the
  /// direction landmark -> camera, 0.6 at 2-4 deg, 0.45 at 4-8, ~0 beyond 16,
  /// nearly independent of the time between them; the synthetic detector
  /// (visible-pixel extent plus independent pixel noise): 0.35 below 1 deg.
  /// Counted as independent, the 250 keyframes of a slow sequence over-weight
  /// the objects against the odometry by about (1+rho)/(1-rho) (fr2_desk: 19x)
  /// and pull a correct trajectory away. With box_corr_angle_deg > 0 a box
  /// after a landmark's first gets the AR(1) information weight
  /// w = (1-rho)/(1+rho), rho = rho0 exp(-dtheta/box_corr_angle_deg), dtheta
  /// the angle at the landmark between this camera and the one of its
  /// previous box (a fit of that form to the fr2_desk measurements: rho0 0.9,
  /// 8 deg). rho0 is the detector's: with box_corr_estimate the online solver
  /// estimates it from the residuals of consecutive boxes of a landmark at the
  /// solved state (Solver::box_correlation(), summary.json), starting from
  /// box_corr_rho0 with the weight of box_corr_prior_pairs unit-variance side
  /// pairs (fr2_desk ends at 0.90, the synthetic scenes at 0.35-0.49); batch
  /// uses box_corr_rho0. 0: every box counts fully.
  double box_corr_angle_deg = 8.0;
  double box_corr_rho0 = 0.5;
  bool box_corr_estimate = true;
  double box_corr_prior_pairs = 200.0;

  /// Online: a keyframe leaving the window leaves each of its box
  /// observations in the problem as a landmark-only factor at its final
  /// (then fixed) pose, up to this many per landmark (at most
  /// cap::kFixedObsPerLandmark); beyond, the oldest is folded into the
  /// landmark's marginal prior. Unlike the marginal prior (a Gaussian frozen
  /// at the landmark's estimate when the keyframe left) these are
  /// re-linearised at every solve, which matters for landmarks seen early
  /// from few views. 0 (default): all go into the marginal prior
  /// (block-diagonal marginalisation only). Measured (docs/SOLVER.md), the
  /// fixed-pose design was worse on every run compared: fr2_desk real boxes,
  /// ATE 0.027 -> 0.038 m with ground-truth odometry and 0.069 -> 0.102 m with
  /// drifting odometry (the fixed poses hold the drift); sparse 3rscan-like
  /// online IoU 0.367 -> 0.352.
  int fixed_observations = 0;
  /// No step shrinks a semi-axis of a landmark with a size prior below this
  /// fraction of its target (the trial is projected onto the bound). 0 disables.
  /// Range [0, 0.5].
  double size_floor_ratio = 0.25;
  /// Gauss-Newton steps on a landmark's own terms (priors + marginal prior)
  /// when it leaves the window (frozen). 0 disables. Range [0, 20].
  int frozen_settle_iterations = 5;

  // --- window ------------------------------------------------------------------
  /// Keyframes in the online window (2..cap::kWindowKeyframes).
  int window_keyframes = static_cast<int>(cap::kWindowKeyframes);
  /// Online: keep the information of keyframes leaving the window as priors
  /// (on the new oldest pose and on each landmark the keyframe saw). When
  /// false the information is discarded (the new oldest pose gets a gauge
  /// prior at its current value).
  bool marginalize = true;
  /// add_landmark on a full map prunes the landmark with the fewest
  /// observations (preferring landmarks not seen in the window, then the
  /// oldest); when false the landmark is refused (kCapacityExceeded).
  bool prune_when_full = true;

  // --- optional time budget (off by default: results then depend only on inputs)
  /// Per-optimize() budget in ns; <= 0 disables it. The core reads no clock:
  /// the caller supplies one through `clock_ns` (nullptr disables the budget).
  std::int64_t time_budget_ns = 0;
  std::int64_t (*clock_ns)() = nullptr;
};

}  // namespace objslam
