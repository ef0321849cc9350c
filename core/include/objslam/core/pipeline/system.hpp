#pragma once
// objslam::System: the per-frame entry point of the core. One frame goes
// left to right once (ARCHITECTURE.md): detections + depth + odometry ->
// front end (SORT tracking, LSAP association, initialisation, priors) ->
// solver (online window or batch) -> map.
//
// The core never reads a clock: callers that want a per-stage time breakdown
// time the two stages themselves (track_and_associate(), then optimise()).
// All memory is owned by the System object and sized at init(); after init()
// the per-frame calls never allocate.
#include <cstdint>

#include "objslam/core/geometry/quadric.hpp"
#include "objslam/core/params.hpp"
#include "objslam/core/types.hpp"

namespace objslam {

class PriorsTable;

enum class AssociationMode : std::uint8_t { kFull, kOracle };
/// Which prior factors are used (the paper's ablation N/O/S/F, Table IV).
enum class PriorMode : std::uint8_t { kNone, kOrientation, kSize, kFull };
enum class SolveMode : std::uint8_t { kOnline, kBatch };

struct SystemConfig {
  Params params;
  SolveMode solve = SolveMode::kOnline;
  AssociationMode association = AssociationMode::kFull;
  PriorMode priors = PriorMode::kFull;
  bool use_depth = true;
  /// A user-given gravity direction (world "up", unit) used when neither an
  /// accelerometer nor a floor fit is available (--gravity).
  bool gravity_given = false;
  Vec3 gravity_up_world = Vec3(0, 0, 1);
};

/// What the caller hands over each frame (all views caller-owned).
struct SystemInput {
  std::int64_t t_ns = 0;
  const Detection* detections = nullptr;
  std::size_t num_detections = 0;
  DepthView depth;                      ///< kind kNone: monocular
  bool odom_valid = false;              ///< false: odometry lost this frame
  Pose odom_T_w_c;                      ///< absolute pose in the odometry frame
  Mat6 odom_cov = Mat6::Identity() * 1e-4;
  bool accel_valid = false;
  Vec3 accel_cam = Vec3::Zero();        ///< specific force in the camera frame
};

struct LandmarkInfo {
  std::uint32_t id = 0;
  Label label;
  Quadric q;
  std::uint32_t observations = 0;
  bool confirmed = false;
  std::int32_t instance = -1;           ///< oracle mode / majority of detections' instance, else -1
};

}  // namespace objslam
