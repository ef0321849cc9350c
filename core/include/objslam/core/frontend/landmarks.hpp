#pragma once
// Landmark metadata and life cycle (the front end's side of the map; the
// solver owns the quadric estimates). Fixed capacity cap::kMaxLandmarks.
//  * create: a new id (ids increase monotonically, never reused);
//  * observe: counts an observation (and its label vote); add_view records
//    the observing box-centre ray (world), whether depth supported it, and
//    widens the landmark's parallax;
//  * co_observed: landmarks matched in the same frame are marked co-visible
//    (a bit per landmark slot) and are never merged;
//  * confirm: the evidence rule of docs/FRONTEND.md ("Evidence before
//    confirmation"): enough observations (confirm_min_obs_depth with depth
//    support, confirm_min_obs_mono without), monocular parallax
//    (confirm_min_parallax_deg at a baseline >= tri_min_baseline_m), and the
//    map's centroid in front of every recorded view, within
//    confirm_max_range_m, projecting inside the view's box; an unconfirmed
//    landmark whose map centroid is behind a camera that saw it is pruned;
//  * prune: an unconfirmed landmark unseen for more than
//    prune_unconfirmed_after_frames frames is removed;
//  * merge: two landmarks with similar or confusable labels (labels_similar,
//    merge_confusable_labels), overlapping extents (centroids closer than
//    merge_dist_ratio x the smaller mean semi-axis, or one centroid inside
//    the other's ellipsoid, or 3-D IoU >= merge_min_iou3d) and mean semi-axes
//    within merge_size_ratio, never matched in the same frame, candidates for
//    merge_consistent_frames consecutive frames ("converged together"), are
//    merged: the one with more observations (then the older) is kept and
//    inherits the other's observations, views, co-visibility and track links.
// Event counters: created, confirmed, merged, pruned (stale + geometry), refused (capacity).
#include <bitset>
#include <cstdint>

#include "objslam/core/frontend/association.hpp"
#include "objslam/core/frontend/frontend_params.hpp"
#include "objslam/core/static_vector.hpp"

namespace objslam {

inline constexpr std::size_t kMaxTrackLinks = 4;
/// Distinct labels counted per landmark for its majority label.
inline constexpr std::size_t kMaxLabelVotes = 4;

/// Box-centre rays kept per landmark (the first view and the most recent distinct ones).
inline constexpr std::size_t kMaxViewRays = 8;

/// One view of a landmark: the ray through its detection's box centre (world).
struct ViewRay {
  Vec3 o = Vec3::Zero();   ///< camera centre (world)
  Vec3 d = Vec3::UnitZ();  ///< unit direction through the box centre (world)
  double half_angle = 0;   ///< angular radius of the box (half its diagonal), rad
  std::uint32_t frame = 0;
  /// The box touches the image border (FrontendParams::border_margin_px): it bounds only the
  /// visible part, so the object's centre need not lie inside it.
  bool cut = false;
};

/// One label's count of observations (majority vote of a landmark's label).
struct LabelVote {
  Label label;
  std::uint32_t count = 0;
};

struct LandmarkMeta {
  std::int32_t id = -1;
  Label label;
  std::uint32_t observations = 0;
  std::uint32_t first_frame = 0, last_frame = 0;
  std::int64_t first_t_ns = 0, last_t_ns = 0;
  bool confirmed = false;
  std::int32_t instance = -1;  ///< oracle mode: the ground-truth instance
  StaticVector<std::int32_t, kMaxTrackLinks> tracks;  ///< SORT track ids linked (most recent kept)
  /// Labels of the detections associated with it; `label` is the most
  /// frequent (ties keep the current one), so a detector's occasional label
  /// confusion neither renames a landmark nor creates a duplicate.
  StaticVector<LabelVote, kMaxLabelVotes> votes;
  std::int32_t merge_partner = -1;
  std::uint32_t merge_streak = 0;
  // Evidence for confirmation.
  std::uint32_t depth_observations = 0;  ///< observations with a depth centroid
  StaticVector<ViewRay, kMaxViewRays> views;  ///< first view + most recent distinct views
  double parallax_deg = 0;
  /// Started in video from a box cut by the border (FrontendParams::border_init_min_hits), not yet
  /// seen whole: its first whole view with depth restarts it (Frontend::reinit_from_whole_view).
  bool started_cut = false;
  // Co-visibility: slot of this landmark, and the slots of landmarks matched in a frame with it.
  std::uint16_t slot = 0;
  std::bitset<cap::kMaxLandmarks> covisible;
};

struct LandmarkEvents {
  std::uint64_t created = 0, confirmed = 0, merged = 0, pruned = 0, refused = 0;
  std::uint64_t pruned_geometry = 0;  ///< of pruned: map centroid behind a camera that saw it
};

struct LandmarkMerge {
  std::int32_t kept = -1, removed = -1;
};

/// True when labels a and b are both in one group of `groups` ("a,b;c,d,e": groups separated by
/// ';', labels by ','; case-insensitive). FrontendParams::merge_confusable_labels.
bool labels_confusable(const char* a, const char* b, const char* groups);

class LandmarkTable {
 public:
  void clear();
  /// New landmark; kCapacityExceeded (counted) when full.
  Status create(const Label& label, std::uint32_t frame, std::int64_t t_ns, std::int32_t* id);
  LandmarkMeta* find(std::int32_t id);
  const LandmarkMeta* find(std::int32_t id) const;
  /// One more observation. label (optional): the observing detection's
  /// label, counted in the landmark's majority vote. Confirmation is confirm()'s.
  Status observe(std::int32_t id, std::uint32_t frame, std::int64_t t_ns, const Label* label = nullptr);
  /// The observing view: camera centre o, box-centre ray d (world), box
  /// angular radius, and whether depth supported the observation.
  Status add_view(std::int32_t id, const Vec3& o, const Vec3& d, double half_angle_rad, bool depth_supported, bool cut,
                  std::uint32_t frame, const FrontendParams& p);
  /// Marks landmarks a and b as seen in the same frame (never merged afterwards).
  void co_observed(std::int32_t a, std::int32_t b);
  bool covisible(std::int32_t a, std::int32_t b) const;
  /// Evidence rule (header comment) for every unconfirmed landmark present in
  /// the map: appends the newly confirmed to *confirmed, and removes (appending
  /// to *pruned) those whose map centroid is behind a camera that saw them.
  void confirm(const MapView& map, const FrontendParams& p, StaticVector<std::int32_t, cap::kMaxLandmarks>* confirmed,
               StaticVector<std::int32_t, cap::kMaxLandmarks>* pruned);
  void link_track(std::int32_t id, std::int32_t track_id);
  void unlink_track(std::int32_t track_id);
  /// Removes stale unconfirmed landmarks, appending their ids to *pruned.
  void prune(std::uint32_t frame, const FrontendParams& p, StaticVector<std::int32_t, cap::kMaxLandmarks>* pruned);
  /// Updates merge streaks from the map's estimates and merges the pairs that
  /// qualify, appending them to *merges.
  void merge(const MapView& map, const FrontendParams& p, StaticVector<LandmarkMerge, cap::kMaxLandmarks>* merges);
  /// Removes a landmark (no event).
  void remove(std::int32_t id);
  /// What the evidence rule says of landmark m with map estimate q (also for tests).
  enum class Evidence : std::uint8_t { kConfirm, kWait, kBehindCamera };
  Evidence evidence(const LandmarkMeta& m, const Quadric& q, const FrontendParams& p) const;

  std::size_t size() const { return lm_.size(); }
  const LandmarkMeta& operator[](std::size_t i) const { return lm_[i]; }
  const LandmarkEvents& events() const { return events_; }

 private:
  void absorb(LandmarkMeta* keep, const LandmarkMeta* drop, const FrontendParams& p);
  StaticVector<LandmarkMeta, cap::kMaxLandmarks> lm_;
  std::bitset<cap::kMaxLandmarks> slot_used_;
  std::int32_t next_id_ = 0;
  LandmarkEvents events_;
};

}  // namespace objslam
