#include "objslam/core/frontend/sort.hpp"

#include "objslam/core/geometry/box.hpp"

namespace objslam {

void SortTracker::reset() {
  tracks_.clear();
  next_id_ = 0;
  counters_ = SortCounters{};
}

int SortTracker::index_of(std::int32_t id) const {
  for (std::size_t i = 0; i < tracks_.size(); ++i)
    if (tracks_[i].id == id) return static_cast<int>(i);
  return -1;
}

void SortTracker::step(const Box* boxes, const Label* labels, const bool* valid, std::size_t n,
                       const FrontendParams& p, std::int32_t* det_track,
                       StaticVector<std::int32_t, cap::kMaxTracks>* died) {
  if (died) died->clear();
  if (n > cap::kMaxDetections) n = cap::kMaxDetections;
  for (std::size_t i = 0; i < n; ++i) det_track[i] = -1;
  for (Track& t : tracks_) {
    t.kf.predict(1.0);
    ++t.age;
    ++t.since_update;
  }
  // Rows: valid detections; columns: tracks.
  std::size_t rows = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (valid[i]) rows_det_[rows++] = static_cast<std::int32_t>(i);
  hungarian_.reset(rows, tracks_.size());
  for (std::size_t r = 0; r < rows; ++r) {
    const Box& b = boxes[rows_det_[r]];
    for (std::size_t c = 0; c < tracks_.size(); ++c) {
      const double iou = box_iou(b, tracks_[c].kf.box());
      if (iou >= p.sort_iou_gate && iou > 0.0) hungarian_.set(r, c, iou);
    }
  }
  hungarian_.solve(Hungarian::Objective::kMaximise, Hungarian::Mode::kPartial, row_to_col_.data());
  for (std::size_t r = 0; r < rows; ++r) {
    const std::size_t i = static_cast<std::size_t>(rows_det_[r]);
    if (row_to_col_[r] >= 0) {
      Track& t = tracks_[static_cast<std::size_t>(row_to_col_[r])];
      t.kf.update(boxes[i]);
      ++t.hits;
      t.since_update = 0;
      if (labels) t.label = labels[i];
      det_track[i] = row_to_col_[r];
    }
  }
  // Deaths first (frees slots for the births); indices of survivors shift, so
  // matched detections are re-pointed by id.
  std::array<std::int32_t, cap::kMaxDetections> det_id{};
  for (std::size_t i = 0; i < n; ++i)
    det_id[i] = det_track[i] >= 0 ? tracks_[static_cast<std::size_t>(det_track[i])].id : -1;
  for (std::size_t k = tracks_.size(); k-- > 0;) {
    if (tracks_[k].since_update > p.sort_max_age) {
      if (died) died->push_back(tracks_[k].id);
      tracks_.erase(k);
      ++counters_.died;
    }
  }
  for (std::size_t i = 0; i < n; ++i) det_track[i] = det_id[i] >= 0 ? index_of(det_id[i]) : -1;
  // Births.
  for (std::size_t r = 0; r < rows; ++r) {
    const std::size_t i = static_cast<std::size_t>(rows_det_[r]);
    if (row_to_col_[r] >= 0) continue;
    Track nt;
    if (nt.kf.init(boxes[i], p) != Status::kOk) continue;
    nt.id = next_id_++;
    nt.hits = 1;
    if (labels) nt.label = labels[i];
    if (!tracks_.push_back(nt)) {
      ++counters_.refused;
      continue;
    }
    ++counters_.born;
    det_track[i] = static_cast<std::int32_t>(tracks_.size() - 1);
  }
}

}  // namespace objslam
