#pragma once
// Long-term data association (paper §III-C, Eq. (4)-(5)): detections of a
// frame against the map's landmarks as a linear sum assignment solved by our
// Hungarian (maximise, partial: a detection may stay unmatched = "new
// landmark" candidate).
//
// Weight of detection i and landmark j (Eq. (4)):
//   w_ij = IoU(b_i, beta(x, q_j)) + w_s psi_ij + w_d / max(||t_j - t_hat_i||, assoc_dist_floor_m)
// psi_ij = 1 when labels_similar(label_i, label_j, s_th) (GloVe distance <= s_th), else 0;
// t_hat_i = the detection's depth-back-projected centroid; the last term is
// omitted without depth. beta is the truncated predicted box (geometry/box.hpp).
// Gate (entry allowed): (IoU >= assoc_min_iou, or with depth
// ||t_j - t_hat_i|| <= assoc_max_dist_m) and w >= assoc_min_weight and, if
// assoc_require_similar_label, psi = 1.
// Track continuity: if detection i's SORT track is associated with landmark j,
// the entry (i, j) is allowed whenever psi = 1 (or labels are not required to
// be similar), even outside the gates, with w_ij + assoc_track_bonus: the LSAP
// moves a track to another landmark only when that one wins by more than the bonus.
#include <array>
#include <cstdint>

#include "objslam/core/frontend/frontend_params.hpp"
#include "objslam/core/frontend/hungarian.hpp"
#include "objslam/core/geometry/quadric.hpp"
#include "objslam/core/types.hpp"

namespace objslam {

/// One landmark of the current map (the solver's estimate).
struct MapLandmark {
  std::int32_t id = -1;
  Quadric q;
  Label label;
  /// Its views determine it (Solver::landmark_constrained); false: its range
  /// along its rays is a guess (FrontendParams::merge_along_rays).
  bool constrained = true;
};

/// The current map, a caller-owned array (at most cap::kMaxLandmarks are read).
struct MapView {
  const MapLandmark* landmarks = nullptr;
  std::size_t count = 0;
};

/// Eq. (4). has_dist false: the distance term is omitted.
double association_weight(double iou, bool similar, bool has_dist, double dist, const FrontendParams& p);

struct AssocDetection {
  Box box = Box::Zero();
  Label label;
  bool valid = false;
  bool has_centroid = false;      ///< t_hat available (depth)
  Vec3 centroid_w = Vec3::Zero();
  std::int32_t track_landmark = -1;  ///< landmark id of the detection's track, -1 = none
};

struct AssocResult {
  std::int32_t map_index = -1;  ///< index into MapView::landmarks, -1 = unmatched
  double weight = 0;            ///< w_ij (including the track bonus when it applied)
  double iou = 0;
  bool via_track = false;       ///< matched landmark is the track's landmark
};

class Associator {
 public:
  /// Associates n detections (n <= cap::kMaxDetections) with the map
  /// (count <= cap::kMaxLandmarks, the rest ignored). out[i] for every i.
  Status associate(const AssocDetection* dets, std::size_t n, const MapView& map, const Pose& T_w_c,
                   const Intrinsics& K, const FrontendParams& p, AssocResult* out);

 private:
  Hungarian h_;
  std::array<Box, cap::kMaxLandmarks> pred_{};
  std::array<std::uint8_t, cap::kMaxLandmarks> vis_{};
  std::array<std::int32_t, cap::kMaxDetections> rows_{};
  std::array<std::int32_t, cap::kMaxDetections> r2c_{};
  std::array<double, cap::kMaxDetections * cap::kMaxLandmarks> iou_{};
};

}  // namespace objslam
