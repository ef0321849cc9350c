#pragma once
// Absolute trajectory error with the semantics of TUM's evaluate_ate.py, the
// one implementation for `objslam eval`, the benchmarks and objslam-vo-eval:
// associate.py's greedy timestamp matching (tum.hpp's associate(), |dt| <
// max_dt seconds), Horn's closed-form rigid alignment (rotation and
// translation, no scale) of the estimate onto the ground truth, then the
// RMSE of the translational residuals.
#include <cstddef>
#include <vector>

#include "objslam/core/geometry/se3.hpp"
#include "objslam/io/tum.hpp"

namespace objslam::io {

/// Horn/Umeyama rigid alignment without scale: the T minimising
/// sum |dst_i - T * src_i|^2 (SVD with the reflection fix). Returns false
/// (and T = identity) when there are fewer than 3 points or sizes differ.
bool horn_align(const std::vector<Vec3>& src, const std::vector<Vec3>& dst, Pose* T);

struct AteStats {
  bool valid = false;        ///< false: fewer than 3 associated pairs
  std::size_t pairs = 0;
  double rmse = 0, mean = 0, median = 0, max = 0;  ///< metres, after alignment
  double rmse_unaligned = 0;  ///< same pairs, identity alignment
  Pose alignment;            ///< gt_frame <- est_frame
};
/// ATE of est against gt: est aligned onto gt over the associated pairs.
AteStats ate(const std::vector<TimedPose>& est, const std::vector<TimedPose>& gt, double max_dt = 0.02);

/// ATE RMSE (m) of est vs gt after aligning est onto gt; -1 when fewer than 3
/// pairs associate. *alignment (optional) receives gt_frame <- est_frame.
double ate_rmse(const std::vector<TimedPose>& est, const std::vector<TimedPose>& gt, Pose* alignment,
                double max_dt = 0.02);

}  // namespace objslam::io
