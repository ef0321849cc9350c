#pragma once
// Trajectory evaluation for the platform tools (objslam-vo-eval) and tests:
// TUM text files and ATE with Horn alignment, TUM semantics (evaluate_ate.py):
// estimated and ground-truth stamps associated one-to-one by nearest time
// within max_dt (default 0.02 s), a rigid (rotation + translation, NO scale)
// alignment of the estimate onto the ground truth in closed form, and the
// RMSE of the translational residuals.
// Errors are reported as "file:line: message".
#include <string>
#include <vector>

#include "objslam/core/geometry/se3.hpp"

namespace objslam::platform {

struct StampedPose {
  double t = 0;  ///< seconds
  Pose T_w_c;
};

/// Reads "t tx ty tz qx qy qz qw" lines ('#' comments and blank lines skipped).
bool read_tum_trajectory(const std::string& path, std::vector<StampedPose>& out, std::string* error);
/// Writes the same format (%.6f stamp, %.6f values); atomically when
/// `atomic` (temp file + rename).
bool write_tum_trajectory(const std::string& path, const std::vector<StampedPose>& poses, bool atomic,
                          std::string* error);

/// One line of a TUM associate.txt: "t_rgb rgb_path t_depth depth_path".
struct AssociatedFrame {
  double t_rgb = 0, t_depth = 0;
  std::string rgb, depth;  ///< relative to the dataset folder
};
bool read_tum_associations(const std::string& path, std::vector<AssociatedFrame>& out, std::string* error);

struct AteResult {
  std::size_t pairs = 0;
  double rmse = 0, mean = 0, median = 0, max = 0;  ///< metres
  Pose T_gt_est;  ///< the alignment applied to the estimate
};

/// Closed-form rigid alignment (Horn / Umeyama without scale) of `est` onto
/// `gt` (same size >= 3, not all collinear). False if degenerate.
bool align_rigid(const std::vector<Vec3>& gt, const std::vector<Vec3>& est, Pose& T_gt_est);

/// ATE of est against gt. False when fewer than 3 pairs associate.
bool compute_ate(const std::vector<StampedPose>& gt, const std::vector<StampedPose>& est, AteResult& out,
                 double max_dt = 0.02);

}  // namespace objslam::platform
