#pragma once
// objslam::System: the per-frame entry point of the core. One frame goes
// left to right once (docs/ARCHITECTURE.md): detections + depth + odometry ->
// front end (SORT tracking, LSAP association, initialisation, priors) ->
// solver (online window or batch) -> map.
//
// The core never reads a clock: callers that want a per-stage time breakdown
// time the two stages themselves (track_and_associate(), then optimize()).
// All memory is owned by the System object and sized at init(); after init()
// the per-frame calls never allocate.
#include <cstdint>

#include "objslam/core/geometry/quadric.hpp"
#include "objslam/core/params.hpp"
#include "objslam/core/types.hpp"

namespace objslam {

class PriorsTable;
struct DetectionOutcome;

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
  /// The caller has an odometry source (the normal case). Then the system
  /// starts at the first frame with valid odometry (its pose anchors the map
  /// in the odometry frame; earlier frames are skipped and counted), and a
  /// frame without odometry after the start is held: no front end, no
  /// keyframe, no pose output (pose_valid() false). When odometry returns the
  /// gap is bridged by the odometry delta across it (the source is continuous
  /// in its own frame unless SystemInput::odom_reset says otherwise).
  /// false: there is no odometry at all (a monocular camera alone); the map
  /// is built with the camera held at the identity.
  bool odometry_expected = true;
};

/// What the caller hands over each frame (all views caller-owned).
struct SystemInput {
  std::int64_t t_ns = 0;
  const Detection* detections = nullptr;
  std::size_t num_detections = 0;
  DepthView depth;                      ///< kind kNone: monocular
  bool odom_valid = false;              ///< false: odometry lost this frame
  Pose odom_T_w_c;                      ///< absolute pose in the odometry frame
  /// Per-frame covariance of the odometry (tangent rho, phi), used only when
  /// odom_cov_given; otherwise the PipelineParams odometry noise model
  /// (proportional to the motion) weighs the keyframe links.
  bool odom_cov_given = false;
  Mat6 odom_cov = Mat6::Identity() * 1e-4;
  /// The odometry source re-initialised (its frame changed, e.g. a visual
  /// odometry that lost track and restarted): the motion across the gap is
  /// unknown, so the first keyframe after it gets only a weak link.
  bool odom_reset = false;
  bool accel_valid = false;
  Vec3 accel_cam = Vec3::Zero();        ///< specific force in the camera frame
};

struct LandmarkInfo {
  std::uint32_t id = 0;
  Label label;
  Quadric q;
  std::uint32_t observations = 0;
  bool confirmed = false;
  /// Its own estimate is determined by its views (Solver::landmark_constrained):
  /// false for a landmark seen with too little parallax and no depth, or
  /// ill-conditioned; such a landmark is kept out of the pose solve.
  bool constrained = false;
  std::int32_t instance = -1;           ///< oracle mode / majority of detections' instance, else -1
};

}  // namespace objslam

#include "objslam/core/solver/solver.hpp"

namespace objslam {

struct SystemCounters {
  std::uint64_t frames = 0;
  std::uint64_t keyframes = 0;
  std::uint64_t odometry_lost = 0;        ///< frames without a valid odometry
  std::uint64_t frames_before_odometry = 0;  ///< skipped: no odometry yet (the start is anchored later)
  std::uint64_t odometry_gaps = 0;        ///< runs of frames without odometry after the start
  std::uint64_t frames_held = 0;          ///< frames inside those gaps (pose held, not output)
  std::uint64_t gaps_bridged = 0;         ///< gaps closed by the odometry delta across them
  std::uint64_t odometry_resets = 0;      ///< odom_reset inputs (weak link instead of a bridge)
  std::uint64_t detections = 0;           ///< detections handed in
  std::uint64_t detections_refused = 0;   ///< beyond cap::kMaxDetections or invalid
  std::uint64_t observations = 0;         ///< box factors added
  std::uint64_t sides_occluded = 0;       ///< box sides masked as hidden by a nearer landmark
  std::uint64_t centroid_observations = 0;  ///< boxes that came with a depth centroid observation
  std::uint64_t depth_observations = 0;     ///< boxes that came with a surface depth observation
  std::uint64_t depth_observations_gated = 0;  ///< surface depths outside their landmark's depth range
  std::uint64_t landmarks_created = 0;
  std::uint64_t landmarks_confirmed = 0;
  std::uint64_t landmarks_merged = 0;
  /// landmarks started cut by the border (video) restarted from their first whole view
  std::uint64_t landmarks_reinitialised = 0;
  std::uint64_t landmarks_pruned = 0;
  std::uint64_t no_prior_class = 0;       ///< new landmarks whose class has no prior (measurement-only size)
  std::uint64_t init_failed = 0;          ///< new-landmark candidates that could not be initialised
  std::uint64_t gravity_from_accel = 0, gravity_from_floor = 0, gravity_from_user = 0;
  std::uint64_t ill_conditioned = 0;      ///< landmarks reported ill-conditioned by the solver
};

class System {
 public:
  System();
  ~System();
  System(const System&) = delete;
  System& operator=(const System&) = delete;

  /// Allocates everything (solver buffers) and resets. `priors` may be null
  /// (built-in COCO-80 table); it must outlive the System.
  Status init(const SystemConfig& cfg, const Intrinsics& K, const PriorsTable* priors);

  /// Stage 1 of a frame: pose prediction from odometry, gravity, SORT
  /// tracking, LSAP association, initialisation of new landmarks with their
  /// priors, keyframe decision and the factors of a keyframe.
  Status track_and_associate(const SystemInput& in);
  /// Stage 2: the online solve over the window (no-op in batch mode and for
  /// non-keyframes); the current pose then follows the solved keyframe.
  /// Landmark life cycle (confirmation, merging, pruning) is the front end's,
  /// in track_and_associate().
  SolveReport optimize();
  /// End of the sequence: batch mode runs its one solve over all keyframes;
  /// online mode runs a final window solve.
  SolveReport finish();

  /// T_w_c estimate of the last frame.
  Pose current_pose() const { return current_pose_; }
  /// false when the last frame has no pose of its own: before the first
  /// odometry, or held inside an odometry gap (SystemConfig::odometry_expected).
  bool pose_valid() const { return pose_valid_; }
  bool last_was_keyframe() const { return last_keyframe_; }
  /// Keyframe the last frame is anchored to and the relative pose
  /// T_kf_frame (from odometry), so that callers can re-anchor frames after
  /// a later solve refined the keyframe (solver().pose()).
  std::int64_t anchor_keyframe() const { return anchor_kf_; }
  Pose anchor_relative() const { return anchor_rel_; }

  /// Landmarks (confirmed and not), ordered by id.
  std::size_t num_landmarks() const;
  bool landmark(std::size_t i, LandmarkInfo* out) const;

  const SystemCounters& counters() const { return counters_; }
  const Solver& solver() const;
  Vec3 gravity_up_world() const { return up_w_; }
  /// Bytes allocated by init(): the front end + solver object and the
  /// solver's buffers (static footprint of the core at run time).
  std::size_t footprint_bytes() const;

  struct Impl;

 private:
  LandmarkPriors priors_of(const DetectionOutcome& o, const Vec3& up, Quadric* q0) const;
  /// The run uses a size prior for this detection's landmark: the prior mode
  /// includes size (full, size), FactorParams::use_size_prior, and the class
  /// has a table entry with a size. The one rule for the size prior factor
  /// (priors_of) and for the surface depth term (FactorParams::depth_obs_sized).
  bool size_prior_in_use(const DetectionOutcome& o) const;
  // The steps of track_and_associate(), in order.
  bool predict_pose(const SystemInput& in, Pose* T_pred, Pose* rel_kf, bool* odom_ok);
  Status run_frontend(const SystemInput& in, const Pose& T_pred, Vec3* up);
  bool decide_keyframe(const SystemInput& in, const Pose& T_pred, bool odom_ok, std::uint32_t frame, Pose* rel_kf);
  void feed_solver(bool keyframe, const Vec3& up);
  /// The surface depth measurement of detection d's box (factors/depth_obs.hpp)
  /// at this keyframe, gated (FactorParams::depth_gate_sigma); false: none.
  bool surface_depth_of(const DetectionOutcome& o, const Detection& d, const BoxMask& mask, DepthMeasurement* dm);

  SystemConfig cfg_;
  Intrinsics K_;
  Impl* impl_ = nullptr;
  SystemCounters counters_;
  Pose current_pose_;
  bool pose_valid_ = false;
  bool last_keyframe_ = false;
  std::int64_t anchor_kf_ = -1;
  Pose anchor_rel_;
  Vec3 up_w_ = Vec3(0, 0, 1);
};

}  // namespace objslam
