#pragma once
// Landmark metadata and life cycle (the front end's side of the map; the
// solver owns the quadric estimates). Fixed capacity cap::kMaxLandmarks.
//  * create: a new id (ids increase monotonically, never reused);
//  * observe: confirmed after confirm_observations observations;
//  * prune: an unconfirmed landmark unseen for more than
//    prune_unconfirmed_after_frames frames is removed;
//  * merge: two landmarks with similar labels (labels_similar), centroids
//    closer than merge_dist_ratio x the smaller mean semi-axis and mean
//    semi-axes within merge_size_ratio, candidates for merge_consistent_frames
//    consecutive frames ("converged together"), are merged: the one with more
//    observations (then the older) is kept and inherits the other's
//    observations and track links.
// Event counters: created, confirmed, merged, pruned, refused (capacity).
#include <cstdint>

#include "objslam/core/frontend/association.hpp"
#include "objslam/core/frontend/frontend_params.hpp"
#include "objslam/core/static_vector.hpp"

namespace objslam {

inline constexpr std::size_t kMaxTrackLinks = 4;
/// Distinct labels counted per landmark for its majority label.
inline constexpr std::size_t kMaxLabelVotes = 4;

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
};

struct LandmarkEvents {
  std::uint64_t created = 0, confirmed = 0, merged = 0, pruned = 0, refused = 0;
};

struct LandmarkMerge {
  std::int32_t kept = -1, removed = -1;
};

class LandmarkTable {
 public:
  void clear();
  /// New landmark; kCapacityExceeded (counted) when full.
  Status create(const Label& label, std::uint32_t frame, std::int64_t t_ns, std::int32_t* id);
  LandmarkMeta* find(std::int32_t id);
  const LandmarkMeta* find(std::int32_t id) const;
  /// One more observation; *just_confirmed true when it confirmed the landmark.
  /// label (optional): the observing detection's label, counted in the
  /// landmark's majority vote.
  Status observe(std::int32_t id, std::uint32_t frame, std::int64_t t_ns, const FrontendParams& p,
                 bool* just_confirmed = nullptr, const Label* label = nullptr);
  void link_track(std::int32_t id, std::int32_t track_id);
  void unlink_track(std::int32_t track_id);
  /// Removes stale unconfirmed landmarks, appending their ids to *pruned.
  void prune(std::uint32_t frame, const FrontendParams& p, StaticVector<std::int32_t, cap::kMaxLandmarks>* pruned);
  /// Updates merge streaks from the map's estimates and merges the pairs that
  /// qualify, appending them to *merges.
  void merge(const MapView& map, const FrontendParams& p, StaticVector<LandmarkMerge, cap::kMaxLandmarks>* merges);
  /// Removes a landmark (no event).
  void remove(std::int32_t id);

  std::size_t size() const { return lm_.size(); }
  const LandmarkMeta& operator[](std::size_t i) const { return lm_[i]; }
  const LandmarkEvents& events() const { return events_; }

 private:
  StaticVector<LandmarkMeta, cap::kMaxLandmarks> lm_;
  std::int32_t next_id_ = 0;
  LandmarkEvents events_;
};

}  // namespace objslam
