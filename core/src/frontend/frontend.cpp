#include "objslam/core/frontend/frontend.hpp"

#include <cmath>

#include "objslam/core/frontend/embeddings.hpp"
#include "objslam/core/frontend/priors.hpp"

namespace objslam {

double class_min_score(const char* label, const FrontendParams& p) {
  const char* e = p.class_min_score;
  if (!e || !label) return p.min_score;
  while (*e) {
    const char* start = e;
    while (*e && *e != ':' && *e != ';') ++e;
    const std::size_t n = static_cast<std::size_t>(e - start);
    double v = -1;
    if (*e == ':') {
      ++e;
      // Decimal number "0.65" (no locale, no heap).
      double x = 0, scale = 0;
      bool digits = false;
      for (; (*e >= '0' && *e <= '9') || *e == '.'; ++e) {
        if (*e == '.') {
          if (scale > 0) break;
          scale = 1;
          continue;
        }
        digits = true;
        if (scale > 0) {
          scale *= 0.1;
          x += (*e - '0') * scale;
        } else {
          x = 10 * x + (*e - '0');
        }
      }
      if (digits) v = x;
      while (*e && *e != ';') ++e;
    }
    bool eq = true;
    std::size_t k = 0;
    for (; k < n && label[k]; ++k) eq = eq && label[k] == start[k];
    if (eq && k == n && label[k] == 0 && v >= 0) return v;
    if (*e == ';') ++e;
  }
  return p.min_score;
}

const char* to_string(IgnoreReason r) {
  switch (r) {
    case IgnoreReason::kNone: return "none";
    case IgnoreReason::kInvalidBox: return "invalid box";
    case IgnoreReason::kLowScore: return "low score";
    case IgnoreReason::kNoTrack: return "no track slot";
    case IgnoreReason::kTentativeTrack: return "tentative track";
    case IgnoreReason::kBorder: return "touches border";
    case IgnoreReason::kInitFailed: return "initialisation failed";
    case IgnoreReason::kLandmarkCapacity: return "landmark capacity";
    case IgnoreReason::kNoInstance: return "no instance (oracle)";
    case IgnoreReason::kCount: break;
  }
  return "unknown";
}

Status Frontend::init(const FrontendParams& p, const PriorsTable* priors, const Intrinsics& K) {
  if (!(K.fx > 0) || !(K.fy > 0) || K.width <= 0 || K.height <= 0 || !std::isfinite(K.cx + K.cy + K.fx + K.fy))
    return Status::kInvalidInput;
  p_ = p;
  priors_ = priors;
  K_ = K;
  prepare_label_distances();
  frame_ = 0;
  has_prev_t_ = false;
  prev_t_ns_ = 0;
  sort_.reset();
  table_.clear();
  gravity_.reset();
  instances_.clear();
  counters_ = FrontendCounters{};
  return Status::kOk;
}

void Frontend::ignore(DetectionOutcome* o, IgnoreReason r) {
  o->action = DetectionAction::kIgnored;
  o->reason = r;
  o->landmark_id = -1;
  ++counters_.ignored;
  ++counters_.ignored_by_reason[static_cast<int>(r)];
}

bool Frontend::make_landmark(const FrameInput& in, std::size_t i, const Vec3& up, Track* trk, DetectionOutcome* o,
                             bool sparse_gap) {
  const Detection& d = in.detections[i];
  // A box cut by the border is not used to initialise: its centre and size
  // are biased. In a sparse sequence with depth, an object may never be seen
  // whole (short arcs: 22 of the 52 objects missed on 3rscan-like short arcs
  // touched the border in every view), so there the depth of its visible part
  // initialises it; the evidence rule still needs a second observation. Only
  // after a sparse gap, not in the first frame: in 30 Hz video the object is
  // usually seen whole later, and a start from a cut first view left the
  // TUM-like maps worse (fr2-like centroid 0.050 -> 0.061 m, fr3-like 0.077 ->
  // 0.089 m, same objects).
  // In video, a track that has stayed cut for border_init_min_hits frames is
  // taken as one that will not come whole (an object at the image edge).
  const bool border = box_touches_border(d.box, K_, p_.border_margin_px);
  const bool border_wait_over = p_.border_init_min_hits > 0 && trk && trk->hits >= p_.border_init_min_hits;
  const bool border_ok =
      border && in.depth.valid() && ((p_.border_init_sparse_depth && sparse_gap) || border_wait_over);
  if (border && !border_ok) {
    ignore(o, IgnoreReason::kBorder);
    return false;
  }
  const ClassPrior* prior = o->prior;  // looked up with the detection checks
  InitResult r;
  Status s = Status::kNotFound;
  if (in.depth.valid()) s = init_from_depth(d.box, in.depth, K_, in.T_w_c, up, p_, &scratch_, &r, prior, border_ok);
  if (s != Status::kOk && border) {
    ignore(o, IgnoreReason::kBorder);
    return false;
  }
  if (border) ++counters_.init_border_depth;
  const bool started_cut = border && !(p_.border_init_sparse_depth && sparse_gap);
  if (s != Status::kOk) {
    const Vec3* c = o->centroid_source == CentroidSource::kTriangulated ? &o->centroid_w : nullptr;
    s = init_from_prior(d.box, K_, in.T_w_c, up, prior, p_, &r, c);
  }
  if (s != Status::kOk) {
    ignore(o, IgnoreReason::kInitFailed);
    return false;
  }
  std::int32_t id = -1;
  if (table_.create(d.label, frame_, in.t_ns, &id) != Status::kOk) {
    ignore(o, IgnoreReason::kLandmarkCapacity);
    return false;
  }
  table_.observe(id, frame_, in.t_ns, &d.label);
  if (LandmarkMeta* m = table_.find(id)) m->started_cut = started_cut;
  o->action = DetectionAction::kNewLandmark;
  o->reason = IgnoreReason::kNone;
  o->landmark_id = id;
  o->init = r.q;
  o->s_o = r.s_o;
  o->init_source = r.source;
  o->init_cut_by_border = border;
  o->init_cut_in_video = started_cut;
  o->prior = prior;
  if (o->centroid_source == CentroidSource::kNone && r.source == InitSource::kDepth) {
    o->centroid_source = CentroidSource::kDepth;
    o->centroid_w = r.t_alpha;
  }
  ++counters_.new_landmarks;
  switch (r.source) {
    case InitSource::kDepth: ++counters_.init_depth; break;
    case InitSource::kClassPrior: ++counters_.init_prior; break;
    case InitSource::kDefaultSize: ++counters_.init_default_size; break;
    case InitSource::kTriangulated: ++counters_.init_triangulated; break;
  }
  if (!prior) ++counters_.no_prior;
  if (trk) {
    trk->landmark_id = id;
    table_.link_track(id, trk->id);
  }
  return true;
}

Status Frontend::process(const FrameInput& in, const MapView& map, FrontendOutput* out) {
  if (!out) return Status::kInvalidInput;
  out->detections.clear();
  out->confirmed.clear();
  out->pruned.clear();
  out->merged.clear();
  if (!in.T_w_c.allFinite()) return Status::kInvalidInput;
  ++frame_;
  ++counters_.frames;
  const Vec3 up = update_gravity(in, out);
  check_detections(in, out);
  track_and_measure(in, out);
  // The first frame counts as sparse: no earlier frame could have given its tracks a hit.
  const bool sparse_gap = has_prev_t_ && static_cast<double>(in.t_ns - prev_t_ns_) * 1e-9 >= p_.depth_init_sparse_gap_s;
  const bool sparse_frame = !has_prev_t_ || sparse_gap;
  prev_t_ns_ = in.t_ns;
  has_prev_t_ = true;
  if (p_.oracle_association) associate_oracle(in, up, sparse_gap, out);
  else associate_map(in, map, up, sparse_frame, sparse_gap, out);
  update_life_cycle(map, out);
  counters_.landmarks = table_.events();
  counters_.sort = sort_.counters();
  out->counters = counters_;
  return Status::kOk;
}

// 1. Gravity: given, else accelerometer / floor plane (GravityEstimator).
Vec3 Frontend::update_gravity(const FrameInput& in, FrontendOutput* out) {
  Vec3 up(0, 0, 1);
  GravitySource src = GravitySource::kNone;
  if (in.up_valid && in.up_w.allFinite() && in.up_w.norm() > 1e-9) {
    up = in.up_w.normalized();
    src = GravitySource::kGiven;
  } else {
    for (const Vec3& a : in.accel_cam) gravity_.add_accel(a, in.T_w_c);
    if (gravity_.want_floor(p_) && in.depth.valid() &&
        gravity_.add_floor(in.depth, K_, in.T_w_c, p_) == Status::kOk)
      ++counters_.floor_fits;
    up = gravity_.up(p_, &src);
  }
  out->up_w = up;
  out->gravity_source = src;
  return up;
}

// 2. Detection checks: finite, large enough, above the class's score threshold.
void Frontend::check_detections(const FrameInput& in, FrontendOutput* out) {
  const std::size_t n = in.detections.size();
  counters_.detections += n;
  for (std::size_t i = 0; i < n; ++i) {
    DetectionOutcome* o = out->detections.emplace_back();
    const Detection& d = in.detections[i];
    o->confidence = std::isfinite(d.score) ? std::fmin(1.0, std::fmax(0.0, d.score)) : 0.0;
    boxes_[i] = d.box;
    labels_[i] = d.label;
    valid_[i] = false;
    const Box& b = d.box;
    if (!b.allFinite() || !(b[2] - b[0] >= p_.min_box_side_px) || !(b[3] - b[1] >= p_.min_box_side_px)) {
      ignore(o, IgnoreReason::kInvalidBox);
      boxes_[i] = Box(0, 0, 1, 1);
      continue;
    }
    if (!(d.score >= class_min_score(d.label.c_str(), p_))) {
      ignore(o, IgnoreReason::kLowScore);
      continue;
    }
    valid_[i] = true;
    // Looked up once per detection: the depth centroid, a match and a new
    // landmark all use it.
    o->prior = priors_ ? priors_->find(d.label.c_str()) : nullptr;
  }
}

// 3. SORT, then each tracked detection's centroid measurement (depth, else
// triangulation of the track's first ray and this one) and its view ray.
void Frontend::track_and_measure(const FrameInput& in, FrontendOutput* out) {
  const std::size_t n = in.detections.size();
  sort_.step(boxes_.data(), labels_.data(), valid_.data(), n, p_, det_track_.data(), &died_);
  for (std::int32_t id : died_) table_.unlink_track(id);
  auto& tracks = sort_.tracks();
  for (std::size_t i = 0; i < n; ++i) {
    if (!valid_[i]) continue;
    DetectionOutcome& o = out->detections[i];
    if (det_track_[i] < 0) {
      ignore(&o, IgnoreReason::kNoTrack);
      valid_[i] = false;
      continue;
    }
    Track& t = tracks[static_cast<std::size_t>(det_track_[i])];
    o.track_id = t.id;
    // Centroid measurement: depth, else triangulation of the track's first ray and this one.
    const Box& b = boxes_[i];
    const double uc = 0.5 * (b[0] + b[2]), vc = 0.5 * (b[1] + b[3]);
    DepthStats st;
    if (in.depth.valid() && box_depth_stats(b, in.depth, p_, &scratch_, &st) == Status::kOk) {
      o.centroid_source = CentroidSource::kDepth;
      o.centroid_c = backproject(K_, uc, vc, depth_centroid_distance(st, b, K_, o.prior, p_));
      o.centroid_w = in.T_w_c * o.centroid_c;
    }
    const Vec3 ray_o = in.T_w_c.t, ray_d = in.T_w_c.R * backproject(K_, uc, vc, 1.0);
    ray_o_[i] = ray_o;
    ray_d_[i] = ray_d;
    half_angle_[i] = std::atan(0.5 * std::hypot((b[2] - b[0]) / K_.fx, (b[3] - b[1]) / K_.fy));
    if (!t.has_ray) {
      t.has_ray = true;
      t.ray_o = ray_o;
      t.ray_d = ray_d;
    } else if (o.centroid_source == CentroidSource::kNone) {
      Vec3 x;
      if (triangulate_rays(t.ray_o, t.ray_d, ray_o, ray_d, p_.tri_min_baseline_m, p_.tri_min_angle_deg, &x)) {
        o.centroid_source = CentroidSource::kTriangulated;
        o.centroid_w = x;
        ++counters_.triangulations;
      }
    }
  }
}

// Detection i joins landmark lm_id with association weight w.
void Frontend::match(const FrameInput& in, std::size_t i, std::int32_t lm_id, double w, const Vec3& up,
                     FrontendOutput* out) {
  DetectionOutcome& o = out->detections[i];
  Track& t = sort_.tracks()[static_cast<std::size_t>(det_track_[i])];
  o.action = DetectionAction::kMatched;
  o.landmark_id = lm_id;
  o.weight = w;
  table_.observe(lm_id, frame_, in.t_ns, &in.detections[i].label);
  if (t.landmark_id >= 0 && t.landmark_id != lm_id) ++counters_.track_switches;
  if (t.landmark_id == lm_id) ++counters_.track_kept;
  t.landmark_id = lm_id;
  table_.link_track(lm_id, t.id);
  ++counters_.matched;
  LandmarkMeta* m = table_.find(lm_id);
  if (m && m->started_cut) reinit_from_whole_view(in, i, up, m, &o);
}

// A landmark started in video from a box cut by the border (make_landmark,
// border_init_min_hits) has a biased start: the visible part's depth and the
// size prior. Its first whole view with depth gives the start the landmark
// would have had without the rule (the same init_from_depth), so it restarts
// from there; the cut views' observations go with the old estimate. Measured
// on the TUM-like scenes: without the restart, tables and couches that came
// whole later kept the cut start (fr3-like table IoU 0.95 -> 0.51).
void Frontend::reinit_from_whole_view(const FrameInput& in, std::size_t i, const Vec3& up, LandmarkMeta* m,
                                      DetectionOutcome* o) {
  const Detection& d = in.detections[i];
  if (!in.depth.valid() || box_touches_border(d.box, K_, p_.border_margin_px)) return;
  InitResult r;
  if (init_from_depth(d.box, in.depth, K_, in.T_w_c, up, p_, &scratch_, &r, o->prior, false) != Status::kOk) return;
  m->started_cut = false;
  o->reinit = true;
  o->init = r.q;
  o->s_o = r.s_o;
  o->init_source = r.source;
  o->init_cut_by_border = false;
  o->init_cut_in_video = false;
  ++counters_.reinit_whole_view;
}

// An unmatched detection starts a landmark once its track has enough hits.
void Frontend::try_new(const FrameInput& in, std::size_t i, const Vec3& up, bool sparse_frame, bool sparse_gap,
                       FrontendOutput* out) {
  DetectionOutcome& o = out->detections[i];
  Track& t = sort_.tracks()[static_cast<std::size_t>(det_track_[i])];
  // Sparse frames with depth: SORT cannot link boxes a long time apart, and depth measures the
  // centroid in this one view; the evidence rule (confirm_min_obs_depth) still needs a second
  // observation, so one-frame false positives never reach the map.
  const bool sparse_depth = o.centroid_source == CentroidSource::kDepth && sparse_frame;
  const int min_hits = sparse_depth ? p_.depth_init_min_hits : p_.sort_min_hits;
  if (t.hits < min_hits) {
    ignore(&o, IgnoreReason::kTentativeTrack);
    return;
  }
  make_landmark(in, i, up, &t, &o, sparse_gap);
}

// 4./5. Oracle association: the detection's instance id names its landmark.
void Frontend::associate_oracle(const FrameInput& in, const Vec3& up, bool sparse_gap, FrontendOutput* out) {
  const std::size_t n = in.detections.size();
  auto& tracks = sort_.tracks();
  for (std::size_t i = 0; i < n; ++i) {
    if (!valid_[i]) continue;
    const std::int32_t inst = in.detections[i].instance;
    if (inst < 0) {
      ignore(&out->detections[i], IgnoreReason::kNoInstance);
      continue;
    }
    std::int32_t lm = -1;
    for (const InstanceLink& l : instances_)
      if (l.instance == inst) lm = l.landmark;
    if (lm >= 0 && table_.find(lm)) {
      match(in, i, lm, 1.0, up, out);
      continue;
    }
    // New landmark for this instance (the tentative-track rule does not apply: identity is known).
    DetectionOutcome& o = out->detections[i];
    Track& t = tracks[static_cast<std::size_t>(det_track_[i])];
    if (make_landmark(in, i, up, &t, &o, sparse_gap)) {
      LandmarkMeta* m = table_.find(o.landmark_id);
      if (m) m->instance = inst;
      bool replaced = false;
      for (InstanceLink& l : instances_)
        if (l.instance == inst) {
          l.landmark = o.landmark_id;
          replaced = true;
        }
      if (!replaced) instances_.push_back(InstanceLink{inst, o.landmark_id});
    }
  }
}

// 4./5. Map association (LSAP on IoU, label similarity and centroid distance),
// the track's own landmark as fall-back, else a new landmark.
void Frontend::associate_map(const FrameInput& in, const MapView& map, const Vec3& up, bool sparse_frame,
                             bool sparse_gap, FrontendOutput* out) {
  const std::size_t n = in.detections.size();
  auto& tracks = sort_.tracks();
  for (std::size_t i = 0; i < n; ++i) {
    AssocDetection& a = adets_[i];
    a.valid = valid_[i];
    a.box = boxes_[i];
    a.label = labels_[i];
    a.has_centroid = valid_[i] && out->detections[i].centroid_source == CentroidSource::kDepth;
    a.centroid_w = out->detections[i].centroid_w;
    a.track_landmark = valid_[i] ? tracks[static_cast<std::size_t>(det_track_[i])].landmark_id : -1;
  }
  const Status s = assoc_.associate(adets_.data(), n, map, in.T_w_c, K_, p_, ares_.data());
  if (s != Status::kOk)
    for (std::size_t i = 0; i < n; ++i) ares_[i] = AssocResult{};
  // Landmarks taken this frame (by id) to keep track fall-backs unique.
  const std::size_t mcount = map.landmarks ? (map.count < cap::kMaxLandmarks ? map.count : cap::kMaxLandmarks) : 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!valid_[i] || ares_[i].map_index < 0) continue;
    match(in, i, map.landmarks[static_cast<std::size_t>(ares_[i].map_index)].id, ares_[i].weight, up, out);
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!valid_[i] || ares_[i].map_index >= 0) continue;
    // The track's landmark is not in the map yet (created, not yet in the
    // solver): keep it unless another detection took it this frame.
    const std::int32_t L = tracks[static_cast<std::size_t>(det_track_[i])].landmark_id;
    if (L >= 0 && table_.find(L)) {
      bool in_map = false;
      for (std::size_t j = 0; j < mcount; ++j) in_map = in_map || map.landmarks[j].id == L;
      bool taken = false;
      for (std::size_t k = 0; k < n; ++k)
        taken = taken || (k != i && out->detections[k].action != DetectionAction::kIgnored &&
                          out->detections[k].landmark_id == L);
      if (!in_map && !taken) {
        match(in, i, L, 0.0, up, out);
        continue;
      }
    }
    try_new(in, i, up, sparse_frame, sparse_gap, out);
  }
}

// 6. Life cycle: views and co-visibility of this frame's landmarks, the
// evidence rule (confirm or prune on geometry), stale pruning, merging.
void Frontend::update_life_cycle(const MapView& map, FrontendOutput* out) {
  const std::size_t n = out->detections.size();
  auto& tracks = sort_.tracks();
  for (std::size_t i = 0; i < n; ++i) {
    const DetectionOutcome& o = out->detections[i];
    if (o.action == DetectionAction::kIgnored || o.landmark_id < 0) continue;
    table_.add_view(o.landmark_id, ray_o_[i], ray_d_[i], half_angle_[i], o.centroid_source == CentroidSource::kDepth,
                    box_touches_border(boxes_[i], K_, p_.border_margin_px), frame_, p_);
    for (std::size_t k = 0; k < i; ++k) {
      const DetectionOutcome& ok = out->detections[k];
      if (ok.action == DetectionAction::kIgnored || ok.landmark_id < 0) continue;
      // Two boxes over one image region (a double detection of one object) are no evidence of two objects.
      const Box& bi = boxes_[i];
      const Box& bk = boxes_[k];
      const double iw = std::fmin(bi[2], bk[2]) - std::fmax(bi[0], bk[0]);
      const double ih = std::fmin(bi[3], bk[3]) - std::fmax(bi[1], bk[1]);
      const double inter = iw > 0 && ih > 0 ? iw * ih : 0.0;
      const double ai = (bi[2] - bi[0]) * (bi[3] - bi[1]), ak = (bk[2] - bk[0]) * (bk[3] - bk[1]);
      const double smaller = std::fmin(ai, ak);
      if (smaller > 0 && inter / smaller >= p_.covis_max_box_overlap) continue;
      table_.co_observed(o.landmark_id, ok.landmark_id);
    }
  }
  table_.confirm(map, p_, &out->confirmed, &out->pruned);
  table_.prune(frame_, p_, &out->pruned);
  for (std::int32_t id : out->pruned) {
    for (Track& t : tracks)
      if (t.landmark_id == id) t.landmark_id = -1;
    for (std::size_t k = instances_.size(); k-- > 0;)
      if (instances_[k].landmark == id) instances_.erase(k);
  }
  // Oracle identities are ground truth: never merged.
  if (!p_.oracle_association) table_.merge(map, p_, &out->merged);
  for (const LandmarkMerge& mg : out->merged) {
    for (Track& t : tracks)
      if (t.landmark_id == mg.removed) t.landmark_id = mg.kept;
    for (InstanceLink& l : instances_)
      if (l.landmark == mg.removed) l.landmark = mg.kept;
  }
}

}  // namespace objslam
