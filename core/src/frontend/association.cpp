#include "objslam/core/frontend/association.hpp"

#include <cmath>

#include "objslam/core/frontend/embeddings.hpp"
#include "objslam/core/geometry/box.hpp"

namespace objslam {

double association_weight(double iou, bool similar, bool has_dist, double dist, const FrontendParams& p) {
  double w = (std::isfinite(iou) ? iou : 0.0) + (similar ? p.assoc_w_semantic : 0.0);
  if (has_dist && std::isfinite(dist)) {
    const double floor = p.assoc_dist_floor_m > 1e-6 ? p.assoc_dist_floor_m : 1e-6;
    w += p.assoc_w_distance / (dist > floor ? dist : floor);
  }
  return w;
}

Status Associator::associate(const AssocDetection* dets, std::size_t n, const MapView& map, const Pose& T_w_c,
                             const Intrinsics& K, const FrontendParams& p, AssocResult* out) {
  if (!out || (n > 0 && !dets)) return Status::kInvalidInput;
  if (n > cap::kMaxDetections) n = cap::kMaxDetections;
  for (std::size_t i = 0; i < n; ++i) out[i] = AssocResult{};
  std::size_t m = map.landmarks ? map.count : 0;
  if (m > cap::kMaxLandmarks) m = cap::kMaxLandmarks;
  for (std::size_t j = 0; j < m; ++j) {
    Box b;
    vis_[j] = predict_box(T_w_c, map.landmarks[j].q, K, &b) == Status::kOk && box_valid(b) ? 1 : 0;
    pred_[j] = vis_[j] ? b : Box::Zero();
  }
  std::size_t rows = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (dets[i].valid) rows_[rows++] = static_cast<std::int32_t>(i);
  if (h_.reset(rows, m) != Status::kOk) return Status::kCapacityExceeded;
  for (std::size_t r = 0; r < rows; ++r) {
    const AssocDetection& d = dets[static_cast<std::size_t>(rows_[r])];
    for (std::size_t j = 0; j < m; ++j) {
      const MapLandmark& L = map.landmarks[j];
      const bool similar = labels_similar(d.label.c_str(), L.label.c_str(), p.assoc_semantic_threshold);
      const bool label_ok = similar || !p.assoc_require_similar_label;
      const double iou = vis_[j] ? box_iou(d.box, pred_[j]) : 0.0;
      iou_[r * cap::kMaxLandmarks + j] = iou;
      const bool has_dist = d.has_centroid && L.q.t.allFinite();
      const double dist = has_dist ? (L.q.t - d.centroid_w).norm() : 0.0;
      const double w = association_weight(iou, similar, has_dist, dist, p);
      if (d.track_landmark >= 0 && d.track_landmark == L.id) {
        if (label_ok) h_.set(r, j, w + p.assoc_track_bonus);
        continue;
      }
      const bool geo_ok = (vis_[j] && iou >= p.assoc_min_iou) || (has_dist && dist <= p.assoc_max_dist_m);
      if (label_ok && geo_ok && w >= p.assoc_min_weight) h_.set(r, j, w);
    }
  }
  const Status s = h_.solve(Hungarian::Objective::kMaximise, Hungarian::Mode::kPartial, r2c_.data());
  if (s != Status::kOk) return s;
  for (std::size_t r = 0; r < rows; ++r) {
    if (r2c_[r] < 0) continue;
    const std::size_t j = static_cast<std::size_t>(r2c_[r]);
    AssocResult& o = out[static_cast<std::size_t>(rows_[r])];
    o.map_index = r2c_[r];
    o.weight = h_.value(r, j);
    o.iou = iou_[r * cap::kMaxLandmarks + j];
    o.via_track = dets[static_cast<std::size_t>(rows_[r])].track_landmark == map.landmarks[j].id;
  }
  return Status::kOk;
}

}  // namespace objslam
