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
  // The defaults describe a 2 % / 0.02 rad/m odometry (the drift model of
  // `objslam synth drift`). A per-frame constant sigma (the former model,
  // 1 mm / 1 mrad) let the object factors bend a correct trajectory: on
  // fr2_desk with ground-truth odometry (slow motion, ~6 mm per frame) it
  // allowed 3.5 mm per keyframe step, 5x the 2 % of the step.
  double odom_noise_trans_per_m = 0.02;   ///< Range [0.002, 0.1].
  double odom_noise_rot_per_m = 0.02;     ///< rad per metre. Range [0.002, 0.1].
  double odom_noise_rot_per_rad = 0.02;   ///< Range [0.002, 0.1].
  double odom_noise_trans_floor = 2e-4;   ///< metres per sqrt(frame). Range [1e-5, 1e-2].
  double odom_noise_rot_floor = 2e-4;     ///< rad per sqrt(frame). Range [1e-5, 1e-2].
};

}  // namespace objslam
