#pragma once
// RGB-D visual odometry implementing hal::OdometrySource (absolute output).
//
// Frame-to-keyframe. For each frame the motion T_cur_kf is estimated by
// (default mode kIcpThenPnp: 2 first, 1 only when 2 fails)
//  1. ORB features of the current image matched (Hamming, ratio test) to the
//     keyframe's ORB features that have depth, then cv::solvePnPRansac
//     (3-D keyframe points -> 2-D current pixels), when enough inliers; and
//  2. cv::rgbd::RgbdICPOdometry (opencv_contrib: photometric + point-to-plane
//     ICP on a pyramid), initialised with the PnP result or, when PnP fails
//     (textureless scenes such as TUM fr3/cabinet), with the constant-velocity
//     prediction. The ICP result is kept when it converges and stays within
//     `max_step_*` of the initial guess; otherwise the PnP result.
// The keyframe is replaced by the current frame once the motion from it
// exceeds keyframe_translation_m / keyframe_rotation_deg or PnP inliers fall
// below keyframe_min_inliers.
//
// Output: pose = T_w_c with w = the first frame's camera; valid = false when
// neither estimator succeeded (the pose is then the constant-velocity
// prediction). After max_lost consecutive lost frames the current frame
// becomes the keyframe at the predicted pose (tracking resumes; drift jumps).
// Covariance: of the motion since the previous measurement, tangent order
// (rho, phi) of se3.hpp; a fixed per-estimator diagonal scaled by
// sqrt(100 / inliers) for PnP (a heuristic, documented in PLATFORM.md).
// Deterministic: the RANSAC RNG is reseeded for every frame.
#include <cstdint>
#include <memory>

#include "objslam/hal/hal.hpp"

namespace objslam::platform {

struct RgbdOdometryOptions {
  /// kIcpThenPnp (default): ICP from the constant-velocity guess, PnP only
  /// when ICP fails. kPnpThenIcp: PnP first, its result initialises ICP.
  enum class Mode : std::uint8_t { kIcpThenPnp, kPnpThenIcp, kPnpOnly, kIcpOnly };
  Mode mode = Mode::kIcpThenPnp;
  int orb_features = 1000;
  double min_depth_m = 0.3, max_depth_m = 4.0;
  double ratio_test = 0.8;
  int pnp_min_inliers = 25;
  double pnp_reproj_px = 3.0;
  int pnp_iterations = 300;
  double icp_max_depth_diff_m = 0.07;  ///< ICP correspondence gate
  int icp_levels = 0;                   ///< pyramid levels; 0: OpenCV's default (4 levels, 7/7/7/10 iterations)
  int icp_iterations = 10;              ///< per level, when icp_levels > 0
  double icp_max_translation_m = 0.5;   ///< per call, relative to the keyframe
  double icp_max_rotation_deg = 30.0;
  double max_step_translation_m = 0.3;  ///< ICP result vs. its initial guess
  double max_step_rotation_deg = 20.0;
  double keyframe_translation_m = 0.10;
  double keyframe_rotation_deg = 8.0;
  int keyframe_min_inliers = 80;
  int max_lost = 3;
};

class RgbdOdometry final : public hal::OdometrySource {
 public:
  explicit RgbdOdometry(RgbdOdometryOptions options = {});
  ~RgbdOdometry() override;
  RgbdOdometry(const RgbdOdometry&) = delete;
  RgbdOdometry& operator=(const RgbdOdometry&) = delete;

  /// Needs colour (RGB8/BGR8/Gray8), depth and intrinsics; false (out.valid
  /// false) on a frame without them.
  bool update(const hal::RgbdFrame& frame, hal::OdometryMeasurement& out) override;
  const char* name() const override { return "rgbd-vo (orb+pnp, rgbd-icp)"; }
  void reset();

  struct Stats {
    std::uint64_t frames = 0, lost = 0, keyframes = 0, pnp_used = 0, icp_used = 0, relocal_resets = 0;
    int last_inliers = 0;
  };
  const Stats& stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace objslam::platform
