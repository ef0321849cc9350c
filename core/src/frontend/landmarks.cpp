#include "objslam/core/frontend/landmarks.hpp"

#include <cmath>

#include "objslam/core/frontend/embeddings.hpp"
#include "objslam/core/frontend/init.hpp"
#include "objslam/core/geometry/iou3d.hpp"

namespace objslam {

namespace {

constexpr double kDegToRad = M_PI / 180.0;

double ray_angle(const Vec3& a, const Vec3& b) {
  return std::acos(std::fmax(-1.0, std::fmin(1.0, a.dot(b))));
}

/// The ray from view v's camera to x (not at the camera) lies inside that
/// view's box, widened by tol_rad.
bool in_view_box(const ViewRay& v, const Vec3& x, double tol_rad) {
  const Vec3 r = x - v.o;
  const double dist = r.norm();
  return dist > 0 && ray_angle(r / dist, v.d) <= v.half_angle + tol_rad;
}

/// 1 when the map's landmark `id` is constrained (MapLandmark::constrained), 0
/// when not, or not among the first m.
int map_constrained(const MapView& map, std::size_t m, std::int32_t id) {
  for (std::size_t j = 0; j < m; ++j)
    if (map.landmarks[j].id == id) return map.landmarks[j].constrained ? 1 : 0;
  return 0;
}

/// x lies in front of (depth_min) and inside the box of every view m recorded.
bool in_every_view_box(const LandmarkMeta& m, const Vec3& x, double tol_rad, double depth_min) {
  if (m.views.empty() || !x.allFinite()) return false;
  for (const ViewRay& v : m.views)
    if (!((x - v.o).dot(v.d) >= depth_min) || !in_view_box(v, x, tol_rad)) return false;
  return true;
}

/// Case-insensitive equality of label a with the n characters at b.
bool label_equals(const char* a, const char* b, std::size_t n) {
  std::size_t k = 0;
  for (; k < n && a[k]; ++k) {
    char x = a[k], y = b[k];
    if (x >= 'A' && x <= 'Z') x = static_cast<char>(x - 'A' + 'a');
    if (y >= 'A' && y <= 'Z') y = static_cast<char>(y - 'A' + 'a');
    if (x != y) return false;
  }
  return k == n && a[k] == 0;
}

}  // namespace

bool labels_confusable(const char* a, const char* b, const char* groups) {
  if (!a || !b || !groups) return false;
  // Walk the groups; in each, look for both labels.
  const char* g = groups;
  while (*g) {
    bool has_a = false, has_b = false;
    const char* e = g;
    while (*e && *e != ';') {
      const char* start = e;
      while (*e && *e != ',' && *e != ';') ++e;
      const std::size_t n = static_cast<std::size_t>(e - start);
      has_a = has_a || label_equals(a, start, n);
      has_b = has_b || label_equals(b, start, n);
      if (*e == ',') ++e;
    }
    if (has_a && has_b) return true;
    g = *e ? e + 1 : e;
  }
  return false;
}

void LandmarkTable::clear() {
  lm_.clear();
  slot_used_.reset();
  next_id_ = 0;
  events_ = LandmarkEvents{};
}

Status LandmarkTable::create(const Label& label, std::uint32_t frame, std::int64_t t_ns, std::int32_t* id) {
  LandmarkMeta* m = lm_.emplace_back();
  if (!m) {
    ++events_.refused;
    return Status::kCapacityExceeded;
  }
  *m = LandmarkMeta{};
  m->id = next_id_++;
  // A free co-visibility slot (the table holds at most kMaxLandmarks, so one is free).
  std::size_t slot = 0;
  while (slot < cap::kMaxLandmarks && slot_used_[slot]) ++slot;
  m->slot = static_cast<std::uint16_t>(slot);
  slot_used_.set(slot);
  for (LandmarkMeta& o : lm_) o.covisible.reset(slot);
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

Status LandmarkTable::observe(std::int32_t id, std::uint32_t frame, std::int64_t t_ns, const Label* label) {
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
  return Status::kOk;
}

/// Adds view v to m's recorded views and widens its parallax (the rule of add_view).
static void record_view(LandmarkMeta* m, const ViewRay& v, const FrontendParams& p) {
  for (const ViewRay& w : m->views) {
    if ((v.o - w.o).norm() < p.tri_min_baseline_m) continue;
    Vec3 x;
    // The two rays must meet in front of both cameras for their angle to be parallax.
    if (!triangulate_rays(w.o, w.d, v.o, v.d, p.tri_min_baseline_m, 0.0, &x)) continue;
    const double a = ray_angle(w.d, v.d) / kDegToRad;
    if (a > m->parallax_deg) m->parallax_deg = a;
  }
  if (!m->views.empty()) {
    const ViewRay& last = m->views.back();
    if (ray_angle(last.d, v.d) < p.view_min_separation_deg * kDegToRad && (v.o - last.o).norm() < p.tri_min_baseline_m)
      return;
  }
  if (m->views.full()) m->views.erase(1);  // keep the first view and the most recent ones
  m->views.push_back(v);
}

Status LandmarkTable::add_view(std::int32_t id, const Vec3& o, const Vec3& d, double half_angle_rad,
                               bool depth_supported, bool cut, std::uint32_t frame, const FrontendParams& p) {
  LandmarkMeta* m = find(id);
  if (!m) return Status::kNotFound;
  if (depth_supported) ++m->depth_observations;
  const double n = d.norm();
  if (!o.allFinite() || !d.allFinite() || !(n > 1e-12)) return Status::kInvalidInput;
  ViewRay v;
  v.o = o;
  v.d = d / n;
  v.half_angle = std::isfinite(half_angle_rad) ? half_angle_rad : 0.0;
  v.frame = frame;
  v.cut = cut;
  record_view(m, v, p);
  return Status::kOk;
}

void LandmarkTable::co_observed(std::int32_t a, std::int32_t b) {
  LandmarkMeta* ma = find(a);
  LandmarkMeta* mb = find(b);
  if (!ma || !mb || ma == mb) return;
  ma->covisible.set(mb->slot);
  mb->covisible.set(ma->slot);
}

bool LandmarkTable::covisible(std::int32_t a, std::int32_t b) const {
  const LandmarkMeta* ma = find(a);
  const LandmarkMeta* mb = find(b);
  return ma && mb && ma->covisible.test(mb->slot);
}

LandmarkTable::Evidence LandmarkTable::evidence(const LandmarkMeta& m, const Quadric& q,
                                                const FrontendParams& p) const {
  if (!q.t.allFinite() || m.views.empty()) return Evidence::kWait;
  // Geometry: in front of every recorded view, within range of the nearest, inside each view's box.
  bool inside_all = true;
  double nearest = -1;
  for (const ViewRay& v : m.views) {
    const Vec3 r = q.t - v.o;
    const double z = r.dot(v.d);
    if (!(z >= p.depth_min_m)) return Evidence::kBehindCamera;
    const double dist = r.norm();
    if (nearest < 0 || dist < nearest) nearest = dist;
    if (!v.cut && !in_view_box(v, q.t, p.confirm_ray_tolerance_deg * kDegToRad)) inside_all = false;
  }
  if (!inside_all || !(nearest <= p.confirm_max_range_m)) return Evidence::kWait;
  const int obs = static_cast<int>(m.observations);
  const bool depth = static_cast<int>(m.depth_observations) >= p.confirm_min_depth_views;
  if (depth) return obs >= p.confirm_min_obs_depth ? Evidence::kConfirm : Evidence::kWait;
  if (obs < p.confirm_min_obs_mono || m.parallax_deg < p.confirm_min_parallax_deg) return Evidence::kWait;
  return Evidence::kConfirm;
}

void LandmarkTable::confirm(const MapView& map, const FrontendParams& p,
                            StaticVector<std::int32_t, cap::kMaxLandmarks>* confirmed,
                            StaticVector<std::int32_t, cap::kMaxLandmarks>* pruned) {
  std::size_t n = map.landmarks ? map.count : 0;
  if (n > cap::kMaxLandmarks) n = cap::kMaxLandmarks;
  for (std::size_t j = 0; j < n; ++j) {
    const MapLandmark& ml = map.landmarks[j];
    LandmarkMeta* m = find(ml.id);
    if (!m || m->confirmed) continue;
    switch (evidence(*m, ml.q, p)) {
      case Evidence::kConfirm:
        m->confirmed = true;
        ++events_.confirmed;
        if (confirmed) confirmed->push_back(m->id);
        break;
      case Evidence::kBehindCamera: {
        const std::int32_t id = m->id;
        if (pruned) pruned->push_back(id);
        remove(id);
        ++events_.pruned;
        ++events_.pruned_geometry;
        break;
      }
      case Evidence::kWait: break;
    }
  }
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
      const std::size_t slot = lm_[i].slot;
      lm_.erase(i);
      slot_used_.reset(slot);
      for (LandmarkMeta& o : lm_) o.covisible.reset(slot);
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
      remove(m.id);
      ++events_.pruned;
    }
  }
}

static double mean_axis(const Quadric& q) { return (q.s[0] + q.s[1] + q.s[2]) / 3.0; }

// merge(): keep takes over drop's evidence, views, co-visibility, time span and tracks.
void LandmarkTable::absorb(LandmarkMeta* keep, const LandmarkMeta* drop, const FrontendParams& p) {
  keep->observations += drop->observations;
  keep->depth_observations += drop->depth_observations;
  for (const ViewRay& v : drop->views) record_view(keep, v, p);
  if (drop->parallax_deg > keep->parallax_deg) keep->parallax_deg = drop->parallax_deg;
  // Co-visibility is inherited: whatever was seen with either was seen with the kept one.
  keep->covisible |= drop->covisible;
  keep->covisible.reset(keep->slot);
  for (LandmarkMeta& o : lm_)
    if (o.covisible.test(drop->slot)) {
      o.covisible.set(keep->slot);
      keep->covisible.set(o.slot);
    }
  if (drop->first_frame < keep->first_frame) {
    keep->first_frame = drop->first_frame;
    keep->first_t_ns = drop->first_t_ns;
  }
  if (drop->last_frame > keep->last_frame) {
    keep->last_frame = drop->last_frame;
    keep->last_t_ns = drop->last_t_ns;
  }
  // Confirmation of the kept landmark is confirm()'s (evidence rule), next frame.
  if (drop->confirmed && !keep->confirmed) {
    keep->confirmed = true;  // the dropped one's evidence already passed the rule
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
}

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
        const LandmarkMeta* mb_meta = find(b.id);
        // Never seen together: two objects matched in one frame are two objects.
        if (a.covisible.test(mb_meta->slot)) continue;
        if (!labels_similar(a.label.c_str(), b.label.c_str(), p.assoc_semantic_threshold) &&
            !labels_confusable(a.label.c_str(), b.label.c_str(), p.merge_confusable_labels))
          continue;
        // Overlapping extents.
        const double d = (qa->q.t - b.q.t).norm();
        // A landmark its views do not determine overlaps along its rays
        // (FrontendParams::merge_along_rays): the other one lies in every
        // box it was seen in, where its own range is only the size prior's.
        const double tol = p.confirm_ray_tolerance_deg * kDegToRad;
        const bool along = p.merge_along_rays && a.confirmed && mb_meta->confirmed &&
                           ((!qa->constrained && b.constrained && in_every_view_box(a, b.q.t, tol, p.depth_min_m)) ||
                            (!b.constrained && qa->constrained && in_every_view_box(*mb_meta, qa->q.t, tol, p.depth_min_m)));
        const bool overlap = d <= p.merge_dist_ratio * (ma < mb ? ma : mb) || qa->q.contains(b.q.t) ||
                             b.q.contains(qa->q.t) || along ||
                             (p.merge_min_iou3d > 0 && iou3d(qa->q, b.q) >= p.merge_min_iou3d);
        if (!overlap) continue;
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
    // Keep the one its views determine (its estimate is the object's place;
    // the other's range was a guess), then the one with more observations,
    // then the older (smaller id).
    const int ca = map_constrained(map, m, a.id), cb = map_constrained(map, m, b->id);
    const bool keep_a = ca != cb ? ca > cb
                                 : a.observations > b->observations || (a.observations == b->observations && a.id < b->id);
    LandmarkMeta* keep = keep_a ? &a : b;
    LandmarkMeta* drop = keep_a ? b : &a;
    absorb(keep, drop, p);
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
