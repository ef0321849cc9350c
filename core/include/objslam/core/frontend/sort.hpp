#pragma once
// SORT short-term tracker (Bewley et al., "Simple Online and Realtime
// Tracking", 2016): one constant-velocity Kalman filter per box track
// (kalman.hpp), Hungarian matching on IoU(predicted track box, detection)
// gated by sort_iou_gate, birth of a track for every unmatched detection,
// death after more than sort_max_age frames without a match. A track counts
// its hits; it is "confirmed" at sort_min_hits. Tracks carry the front end's
// data: the landmark they are associated with and the first box-centre ray
// (for monocular triangulation). Fixed capacity cap::kMaxTracks: a detection
// that finds no free track slot gets no track (counted).
#include <cstdint>

#include "objslam/core/frontend/frontend_params.hpp"
#include "objslam/core/frontend/hungarian.hpp"
#include "objslam/core/frontend/kalman.hpp"
#include "objslam/core/static_vector.hpp"
#include "objslam/core/types.hpp"

namespace objslam {

struct Track {
  std::int32_t id = -1;
  BoxKalman kf;
  int hits = 0;               ///< frames with a matched detection (birth included)
  int age = 0;                ///< frames since birth
  int since_update = 0;       ///< frames since the last match (0 = matched this frame)
  Label label;                ///< label of the last matched detection
  // Front-end data.
  std::int32_t landmark_id = -1;  ///< associated landmark, -1 = none
  bool has_ray = false;           ///< first box-centre ray (world), for triangulation
  Vec3 ray_o = Vec3::Zero(), ray_d = Vec3::Zero();
};

struct SortCounters {
  std::uint64_t born = 0, died = 0, refused = 0;
};

class SortTracker {
 public:
  void reset();
  /// One frame: predicts every track, matches the n boxes (valid[i] false =
  /// skip detection i), updates/creates/kills tracks. det_track[i] = index of
  /// detection i's track in tracks() (after this call), or -1.
  /// died (optional) receives the ids of the tracks that died.
  void step(const Box* boxes, const Label* labels, const bool* valid, std::size_t n, const FrontendParams& p,
            std::int32_t* det_track, StaticVector<std::int32_t, cap::kMaxTracks>* died = nullptr);

  StaticVector<Track, cap::kMaxTracks>& tracks() { return tracks_; }
  const StaticVector<Track, cap::kMaxTracks>& tracks() const { return tracks_; }
  /// Index of the track with this id, or -1.
  int index_of(std::int32_t id) const;
  const SortCounters& counters() const { return counters_; }

 private:
  StaticVector<Track, cap::kMaxTracks> tracks_;
  Hungarian hungarian_;
  std::array<std::int32_t, cap::kMaxDetections> row_to_col_{};
  std::array<std::int32_t, cap::kMaxDetections> rows_det_{};
  std::int32_t next_id_ = 0;
  SortCounters counters_;
};

}  // namespace objslam
