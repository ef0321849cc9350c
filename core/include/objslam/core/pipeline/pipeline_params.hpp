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
};

}  // namespace objslam
