#pragma once
// Parameters of the pipeline glue (keyframe selection); part of objslam::Params.
#include <cstdint>

namespace objslam {

struct PipelineParams {
  /// A frame becomes a keyframe when the camera moved this far from the last
  /// keyframe (metres) ... Range [0.02, 0.5].
  double keyframe_min_trans_m = 0.08;
  /// ... or turned this much (rad) ... Range [0.02, 0.5].
  double keyframe_min_rot_rad = 0.08;
  /// ... or this many frames passed (with detections). Range [1, 60].
  int keyframe_max_gap = 15;
  /// A detection that needs a new landmark forces a keyframe once this many
  /// frames passed since the last one. Range [1, 30].
  int keyframe_min_gap = 3;

  // ---- odometry noise model (used when SystemInput::odom_cov_given is false) ----
  // Odometry error grows with the motion, not with the frame count: a wheel or
  // visual-inertial odometry drifts by a fraction of the distance (scale
  // error) and a heading error per metre, and a camera at rest does not drift.
  // Per keyframe step with odometry delta (d metres, theta rad) over n frames:
  //   sigma_t^2 = (trans_per_m d)^2 + n trans_floor^2
  //   sigma_r^2 = (rot_per_m d + rot_per_rad theta)^2 + n rot_floor^2
  // Defaults: 1 % of the distance, 0.01 rad/m + 1 % of the rotation, the
  // accuracy of a good wheel-inertial or visual-inertial odometry. A per-frame
  // constant sigma (the former model, 1 mm / 1 mrad) was 5x too loose on
  // fr2_desk's slow motion (6 mm/frame: 3.5 mm per keyframe step) and let the
  // object factors shrink its correct trajectory by 3 % (ATE 0.085 m), and 5x
  // too tight on 1 Hz sparse scenes. Measured (docs/PIPELINE.md): 2 % let the
  // objects pull correct sparse trajectories (3rscan-like IoU 0.38), 1 % with
  // landmark maturity at 10 views gives 0.51, and still corrects drift
  // (fr2_desk 0.31 -> 0.06 m, fr3-like 0.016 -> 0.011 m).
  double odom_noise_trans_per_m = 0.01;   ///< Range [0.002, 0.1].
  double odom_noise_rot_per_m = 0.01;     ///< rad per metre. Range [0.002, 0.1].
  double odom_noise_rot_per_rad = 0.01;   ///< Range [0.002, 0.1].
  double odom_noise_trans_floor = 2e-4;   ///< metres per sqrt(frame). Range [1e-5, 1e-2].
  double odom_noise_rot_floor = 2e-4;     ///< rad per sqrt(frame). Range [1e-5, 1e-2].

  // ---- occlusion (box sides that are not the object's outline) ----
  /// A detector boxes the visible part of an object (a modal box). A side of
  /// the box that lies inside the box of another landmark seen in the same
  /// frame, and wholly in front of it, is where that object hides it: the
  /// side is masked in the box factor like a side at the image border
  /// (docs/SOLVER.md, "Occluded sides"). false: every side inside the image
  /// constrains.
  bool mask_occluded_sides = true;
  /// ... a side counts as hidden when it lies within the occluder's box or less
  /// than this many pixels outside it (a modal box ends at the occluder's
  /// edge), and the occluder's box spans at least half of it. Range [0, 50].
  double occlusion_margin_px = 4.0;

  // ---- landmark shape ----
  /// Landmarks of a class whose prior is box-shaped (ClassPrior::box_shaped:
  /// tables, desks) are boxes (QuadricShape::kBox) when both its size and
  /// its orientation prior act (--priors full): their predicted image box is
  /// that of the projected corners; until they are mature they are solved
  /// as the inscribed ellipsoid (SolverParams::box_after_maturity). false:
  /// every landmark is an ellipsoid (the paper's model). docs/GEOMETRY.md,
  /// "Box-shaped landmarks".
  bool box_shaped_tables = true;
};

}  // namespace objslam
