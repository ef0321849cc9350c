#pragma once
// objslam::Frontend: one frame of detections -> for each detection "matched
// landmark id", "new landmark" (with its initial quadric) or "ignored" (with
// a reason). The integrator hands the result to the solver (new landmarks,
// box factors, priors) and gives the solver's landmarks back next frame as a
// MapView. Fixed capacity, no heap after construction (the object is large,
// a few hundred KiB: allocate it once, statically or at initialisation).
//
// Per frame (process()):
//  1. gravity: FrameInput::up_w when given, else accelerometer samples
//     (accumulated), else floor-plane fits on depth, else the user vector;
//  2. detection checks: finite box of at least min_box_side_px, score >= min_score,
//     at most cap::kMaxDetections;
//  3. SORT (sort.hpp) gives every valid detection a short-term track;
//  4. association: oracle mode maps Detection::instance to a landmark; else
//     the LSAP of association.hpp (with t_hat from depth);
//  5. unmatched detections whose track has >= sort_min_hits hits and that do
//     not touch the border become new landmarks: init_from_depth, or without
//     (usable) depth init_from_prior (class prior, or measurement-only size,
//     or the triangulated centroid once the track has enough parallax);
//  6. landmark life cycle: observations/confirmation, pruning, merging.
// A detection's track keeps its landmark (track -> landmark id).
#include <cstdint>

#include "objslam/core/frontend/association.hpp"
#include "objslam/core/frontend/frontend_params.hpp"
#include "objslam/core/frontend/gravity.hpp"
#include "objslam/core/frontend/init.hpp"
#include "objslam/core/frontend/landmarks.hpp"
#include "objslam/core/frontend/sort.hpp"
#include "objslam/core/static_vector.hpp"

namespace objslam {

class PriorsTable;
struct ClassPrior;

inline constexpr std::size_t kMaxAccelSamples = 64;

struct FrameInput {
  std::int64_t t_ns = 0;
  StaticVector<Detection, cap::kMaxDetections> detections;
  DepthView depth;                 ///< kind kNone: monocular
  Pose T_w_c;                      ///< predicted camera pose (world <- camera)
  bool up_valid = false;           ///< up_w given by the caller (e.g. a gravity estimate it trusts)
  Vec3 up_w = Vec3(0, 0, 1);       ///< gravity "up" in the world frame (unit)
  /// Accelerometer samples since the previous frame (camera frame, specific force).
  StaticVector<Vec3, kMaxAccelSamples> accel_cam;
};

enum class DetectionAction : std::uint8_t { kIgnored, kMatched, kNewLandmark };

enum class IgnoreReason : std::uint8_t {
  kNone = 0,
  kInvalidBox,        ///< non-finite, empty or smaller than min_box_side_px
  kLowScore,          ///< score < min_score
  kNoTrack,           ///< no free SORT track slot
  kTentativeTrack,    ///< unmatched, track has fewer than sort_min_hits hits
  kBorder,            ///< unmatched, box touches the border margin: not used to initialise
  kInitFailed,        ///< initialisation failed (no usable depth and no monocular fallback)
  kLandmarkCapacity,  ///< landmark table full
  kNoInstance,        ///< oracle mode: detection without instance
  kCount
};
const char* to_string(IgnoreReason r);

/// Score threshold of a label: its FrontendParams::class_min_score entry, else min_score.
double class_min_score(const char* label, const FrontendParams& p);

/// Where a detection's centroid measurement (DetectionOutcome::centroid_w) comes from.
enum class CentroidSource : std::uint8_t { kNone, kDepth, kTriangulated };

struct DetectionOutcome {
  DetectionAction action = DetectionAction::kIgnored;
  IgnoreReason reason = IgnoreReason::kNone;
  std::int32_t landmark_id = -1;  ///< matched or new landmark
  std::int32_t track_id = -1;     ///< SORT track, -1 = none
  double weight = 0;              ///< association weight (matched, full mode)
  // New landmarks only:
  Quadric init;                   ///< initial quadric (world)
  Vec3 s_o = Vec3::Ones();        ///< initial semi-axes (size prior's s_o)
  InitSource init_source = InitSource::kDepth;
  /// Initialised from a box cut by the image border (FrontendParams::border_init_sparse_depth):
  /// its depth centroid is that of the visible part, so it is no centroid measurement.
  bool init_cut_by_border = false;
  /// ... and in video (FrontendParams::border_init_min_hits), not after a sparse gap: the
  /// landmark stays off the poses until its first whole view restarts it (LandmarkPriors::hold_poses).
  bool init_cut_in_video = false;
  /// Matched only: the landmark was started from a box cut by the border in video
  /// (FrontendParams::border_init_min_hits) and this is its first whole view with
  /// depth, so `init` (and s_o, init_source) restarts it from this view.
  bool reinit = false;
  // Data for the priors (set for every valid detection; used for matched and new ones):
  const ClassPrior* prior = nullptr;  ///< the class's prior (nullptr: no prior, size is measurement-only)
  double confidence = 0;          ///< p: detector score clamped to [0, 1]
  // Centroid measurement t_alpha (world) of this detection, when available.
  CentroidSource centroid_source = CentroidSource::kNone;
  Vec3 centroid_w = Vec3::Zero();
  /// With kDepth: the same point in the camera frame (the depth centroid
  /// observation, factors/centroid_obs.hpp).
  Vec3 centroid_c = Vec3::Zero();
};

struct FrontendCounters {
  std::uint64_t frames = 0, detections = 0, matched = 0, new_landmarks = 0, ignored = 0;
  std::uint64_t ignored_by_reason[static_cast<int>(IgnoreReason::kCount)] = {};
  std::uint64_t init_depth = 0, init_prior = 0, init_default_size = 0, init_triangulated = 0;
  std::uint64_t init_border_depth = 0;  ///< of those, from depth with a box cut by the border
  std::uint64_t reinit_whole_view = 0;  ///< landmarks started cut (video) restarted from their first whole view
  std::uint64_t no_prior = 0;          ///< new landmarks of a class without a prior (measurement-only size)
  std::uint64_t track_switches = 0;    ///< a track moved to another landmark
  std::uint64_t track_kept = 0;        ///< matches through a track's existing landmark
  std::uint64_t triangulations = 0;
  std::uint64_t floor_fits = 0;
  LandmarkEvents landmarks;
  SortCounters sort;
};

struct FrontendOutput {
  /// One entry per FrameInput::detections entry, same order.
  StaticVector<DetectionOutcome, cap::kMaxDetections> detections;
  StaticVector<std::int32_t, cap::kMaxLandmarks> confirmed;     ///< landmarks confirmed this frame
  StaticVector<std::int32_t, cap::kMaxLandmarks> pruned;        ///< to remove from the map
  StaticVector<LandmarkMerge, cap::kMaxLandmarks> merged;       ///< removed merged into kept
  Vec3 up_w = Vec3(0, 0, 1);
  GravitySource gravity_source = GravitySource::kNone;
  FrontendCounters counters;  ///< cumulative
};

class Frontend {
 public:
  /// priors may be nullptr (no class priors). kInvalidInput for bad intrinsics.
  Status init(const FrontendParams& p, const PriorsTable* priors, const Intrinsics& K);
  Status process(const FrameInput& in, const MapView& map, FrontendOutput* out);

  const LandmarkTable& landmarks() const { return table_; }
  const SortTracker& tracker() const { return sort_; }
  const FrontendCounters& counters() const { return counters_; }
  const FrontendParams& params() const { return p_; }

 private:
  void ignore(DetectionOutcome* o, IgnoreReason r);
  bool make_landmark(const FrameInput& in, std::size_t i, const Vec3& up, Track* trk, DetectionOutcome* o,
                     bool sparse_gap);
  // The stages of process(), in order.
  Vec3 update_gravity(const FrameInput& in, FrontendOutput* out);
  void check_detections(const FrameInput& in, FrontendOutput* out);
  void track_and_measure(const FrameInput& in, FrontendOutput* out);
  void associate_oracle(const FrameInput& in, const Vec3& up, bool sparse_gap, FrontendOutput* out);
  void associate_map(const FrameInput& in, const MapView& map, const Vec3& up, bool sparse_frame, bool sparse_gap,
                     FrontendOutput* out);
  void update_life_cycle(const MapView& map, FrontendOutput* out);
  void match(const FrameInput& in, std::size_t i, std::int32_t lm_id, double w, const Vec3& up, FrontendOutput* out);
  void reinit_from_whole_view(const FrameInput& in, std::size_t i, const Vec3& up, LandmarkMeta* m,
                              DetectionOutcome* o);
  void try_new(const FrameInput& in, std::size_t i, const Vec3& up, bool sparse_frame, bool sparse_gap,
               FrontendOutput* out);

  FrontendParams p_;
  const PriorsTable* priors_ = nullptr;
  Intrinsics K_;
  std::uint32_t frame_ = 0;
  std::int64_t prev_t_ns_ = 0;  ///< previous frame's time (sparse-frame test)
  bool has_prev_t_ = false;
  SortTracker sort_;
  Associator assoc_;
  LandmarkTable table_;
  GravityEstimator gravity_;
  DepthScratch scratch_;
  FrontendCounters counters_;
  // Per-frame scratch.
  std::array<Box, cap::kMaxDetections> boxes_{};
  std::array<Label, cap::kMaxDetections> labels_{};
  std::array<bool, cap::kMaxDetections> valid_{};
  std::array<std::int32_t, cap::kMaxDetections> det_track_{};
  std::array<Vec3, cap::kMaxDetections> ray_o_{}, ray_d_{};  ///< box-centre rays (world)
  std::array<double, cap::kMaxDetections> half_angle_{};     ///< box angular radius, rad
  std::array<AssocDetection, cap::kMaxDetections> adets_{};
  std::array<AssocResult, cap::kMaxDetections> ares_{};
  StaticVector<std::int32_t, cap::kMaxTracks> died_;
  // Oracle mode: instance -> landmark id.
  struct InstanceLink {
    std::int32_t instance = -1, landmark = -1;
  };
  StaticVector<InstanceLink, cap::kMaxLandmarks> instances_;
};

}  // namespace objslam
