#include "objslam/core/frontend/landmarks.hpp"

#include <cmath>

#include "objslam/core/frontend/embeddings.hpp"

namespace objslam {

void LandmarkTable::clear() {
  lm_.clear();
  next_id_ = 0;
  events_ = LandmarkEvents{};
}

Status LandmarkTable::create(const Label& label, std::uint32_t frame, std::int64_t t_ns, std::int32_t* id) {
  LandmarkMeta* m = lm_.emplace_back();
  if (!m) {
    ++events_.refused;
    return Status::kCapacityExceeded;
  }
  m->id = next_id_++;
  m->label = label;
  m->first_frame = m->last_frame = frame;
  m->first_t_ns = m->last_t_ns = t_ns;
  ++events_.created;
  if (id) *id = m->id;
  return Status::kOk;
}

LandmarkMeta* LandmarkTable::find(std::int32_t id) {
  for (LandmarkMeta& m : lm_)
    if (m.id == id) return &m;
  return nullptr;
}

const LandmarkMeta* LandmarkTable::find(std::int32_t id) const {
  for (const LandmarkMeta& m : lm_)
    if (m.id == id) return &m;
  return nullptr;
}

Status LandmarkTable::observe(std::int32_t id, std::uint32_t frame, std::int64_t t_ns, const FrontendParams& p,
                              bool* just_confirmed, const Label* label) {
  if (just_confirmed) *just_confirmed = false;
  LandmarkMeta* m = find(id);
  if (!m) return Status::kNotFound;
  ++m->observations;
  if (label && !label->empty()) {
    LabelVote* v = nullptr;
    for (LabelVote& x : m->votes)
      if (x.label == *label) v = &x;
    if (!v && m->votes.full()) {
      // Replace the weakest other label (deterministic: the first of the least counted).
      std::size_t w = 0;
      for (std::size_t k = 1; k < m->votes.size(); ++k)
        if (m->votes[k].count < m->votes[w].count) w = k;
      m->votes[w] = LabelVote{*label, 0};
      v = &m->votes[w];
    }
    if (!v) {
      v = m->votes.emplace_back();
      v->label = *label;
    }
    ++v->count;
    std::uint32_t cur = 0;
    for (const LabelVote& x : m->votes)
      if (x.label == m->label) cur = x.count;
    if (v->count > cur) m->label = v->label;
  }
  m->last_frame = frame;
  m->last_t_ns = t_ns;
  if (!m->confirmed && static_cast<int>(m->observations) >= p.confirm_observations) {
    m->confirmed = true;
    ++events_.confirmed;
    if (just_confirmed) *just_confirmed = true;
  }
  return Status::kOk;
}

void LandmarkTable::link_track(std::int32_t id, std::int32_t track_id) {
  LandmarkMeta* m = find(id);
  if (!m) return;
  for (std::int32_t t : m->tracks)
    if (t == track_id) return;
  if (m->tracks.full()) m->tracks.erase(0);  // keep the most recent links
  m->tracks.push_back(track_id);
}

void LandmarkTable::unlink_track(std::int32_t track_id) {
  for (LandmarkMeta& m : lm_)
    for (std::size_t k = m.tracks.size(); k-- > 0;)
      if (m.tracks[k] == track_id) m.tracks.erase(k);
}

void LandmarkTable::remove(std::int32_t id) {
  for (std::size_t i = 0; i < lm_.size(); ++i)
    if (lm_[i].id == id) {
      lm_.erase(i);
      return;
    }
}

void LandmarkTable::prune(std::uint32_t frame, const FrontendParams& p,
                          StaticVector<std::int32_t, cap::kMaxLandmarks>* pruned) {
  for (std::size_t i = lm_.size(); i-- > 0;) {
    const LandmarkMeta& m = lm_[i];
    if (m.confirmed) continue;
    if (static_cast<std::int64_t>(frame) - static_cast<std::int64_t>(m.last_frame) >
        static_cast<std::int64_t>(p.prune_unconfirmed_after_frames)) {
      if (pruned) pruned->push_back(m.id);
      lm_.erase(i);
      ++events_.pruned;
    }
  }
}

static double mean_axis(const Quadric& q) { return (q.s[0] + q.s[1] + q.s[2]) / 3.0; }

void LandmarkTable::merge(const MapView& map, const FrontendParams& p,
                          StaticVector<LandmarkMerge, cap::kMaxLandmarks>* merges) {
  std::size_t m = map.landmarks ? map.count : 0;
  if (m > cap::kMaxLandmarks) m = cap::kMaxLandmarks;
  // Best partner of every table landmark present in the map.
  for (LandmarkMeta& a : lm_) {
    const MapLandmark* qa = nullptr;
    for (std::size_t j = 0; j < m; ++j)
      if (map.landmarks[j].id == a.id) qa = &map.landmarks[j];
    std::int32_t partner = -1;
    double best = 0;
    if (qa && qa->q.allFinite()) {
      for (std::size_t j = 0; j < m; ++j) {
        const MapLandmark& b = map.landmarks[j];
        if (b.id == a.id || !find(b.id) || !b.q.allFinite()) continue;
        const double ma = mean_axis(qa->q), mb = mean_axis(b.q);
        if (!(ma > 0) || !(mb > 0)) continue;
        const double ratio = ma > mb ? ma / mb : mb / ma;
        if (ratio > p.merge_size_ratio) continue;
        const double d = (qa->q.t - b.q.t).norm();
        if (d > p.merge_dist_ratio * (ma < mb ? ma : mb)) continue;
        if (!labels_similar(a.label.c_str(), b.label.c_str(), p.assoc_semantic_threshold)) continue;
        if (partner < 0 || d < best) {
          partner = b.id;
          best = d;
        }
      }
    }
    if (partner >= 0 && partner == a.merge_partner) {
      ++a.merge_streak;
    } else {
      a.merge_partner = partner;
      a.merge_streak = partner >= 0 ? 1u : 0u;
    }
  }
  // Merge pairs whose streak is long enough (each landmark at most once per call).
  for (std::size_t i = 0; i < lm_.size(); ++i) {
    LandmarkMeta& a = lm_[i];
    if (a.merge_partner < 0 || static_cast<int>(a.merge_streak) < p.merge_consistent_frames) continue;
    LandmarkMeta* b = find(a.merge_partner);
    if (!b) continue;
    // Keep the one with more observations, then the older (smaller id).
    const bool keep_a = a.observations > b->observations || (a.observations == b->observations && a.id < b->id);
    LandmarkMeta* keep = keep_a ? &a : b;
    LandmarkMeta* drop = keep_a ? b : &a;
    keep->observations += drop->observations;
    if (drop->first_frame < keep->first_frame) {
      keep->first_frame = drop->first_frame;
      keep->first_t_ns = drop->first_t_ns;
    }
    if (drop->last_frame > keep->last_frame) {
      keep->last_frame = drop->last_frame;
      keep->last_t_ns = drop->last_t_ns;
    }
    if (!keep->confirmed && static_cast<int>(keep->observations) >= p.confirm_observations) {
      keep->confirmed = true;
      ++events_.confirmed;
    }
    for (std::int32_t t : drop->tracks) {
      bool have = false;
      for (std::int32_t k : keep->tracks) have = have || k == t;
      if (!have) {
        if (keep->tracks.full()) keep->tracks.erase(0);
        keep->tracks.push_back(t);
      }
    }
    keep->merge_partner = -1;
    keep->merge_streak = 0;
    if (merges) merges->push_back(LandmarkMerge{keep->id, drop->id});
    ++events_.merged;
    const std::int32_t drop_id = drop->id;
    // Partners pointing at the dropped landmark restart.
    for (LandmarkMeta& o : lm_)
      if (o.merge_partner == drop_id) {
        o.merge_partner = -1;
        o.merge_streak = 0;
      }
    remove(drop_id);
    i = static_cast<std::size_t>(-1);  // restart: indices shifted (bounded: each pass removes one)
  }
}

}  // namespace objslam
