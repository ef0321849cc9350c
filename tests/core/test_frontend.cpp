// Frontend::process on generated sequences: known quadrics projected from a
// moving camera (seeded box noise, missed detections, ray-cast depth with a
// floor), counting identity switches; oracle mode; monocular mode; and a
// no-heap check of process() over a few hundred frames (counting operator new
// in this TU + EIGEN_RUNTIME_NO_MALLOC).
#define EIGEN_RUNTIME_NO_MALLOC
#include <catch2/catch.hpp>

#include <Eigen/Geometry>
#include <atomic>
#include <array>
#include <cmath>
#include <cstdlib>
#include <map>
#include <memory>
#include <new>
#include <random>
#include <set>
#include <vector>

#include "objslam/core/frontend/frontend.hpp"
#include "objslam/core/frontend/init.hpp"
#include "objslam/core/frontend/priors.hpp"
#include "objslam/core/geometry/box.hpp"
#include "core_test_util.hpp"

// ---- allocation counting (this TU replaces the global operator new) --------
static std::atomic<long> g_allocs{0};
static std::atomic<bool> g_count{false};
void* operator new(std::size_t n) {
  if (g_count.load()) ++g_allocs;
  void* p = std::malloc(n ? n : 1);
  if (!p) std::abort();
  return p;
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

using namespace objslam;

namespace {

struct Object {
  Quadric q;
  const char* label;
};

Intrinsics intr() { return objslam::test::small_K(280); }

Pose look_at(const Vec3& c, const Vec3& target) {
  Pose T;
  const Vec3 z = (target - c).normalized();
  const Vec3 x = z.cross(Vec3(0, 0, 1)).normalized();
  const Vec3 y = z.cross(x);
  T.R.col(0) = x;
  T.R.col(1) = y;
  T.R.col(2) = z;
  T.t = c;
  return T;
}

Quadric quad(double x, double y, double z, double sx, double sy, double sz, double yaw) {
  Quadric q;
  q.R = so3::Exp(Vec3(0, 0, yaw));
  q.t = Vec3(x, y, z);
  q.s = Vec3(sx, sy, sz);
  return q;
}

// The scene and its generator; every buffer is allocated in the constructor.
struct Sequence {
  Intrinsics K = intr();
  std::vector<Object> objects;
  std::vector<float> depth;
  std::mt19937 rng;
  int frames;
  bool with_depth;
  double miss_rate;

  Sequence(std::uint32_t seed, int n_frames, bool depth_on, double miss)
      : rng(seed), frames(n_frames), with_depth(depth_on), miss_rate(miss) {
    objects.push_back({quad(0.8, 0.5, 0.45, 0.25, 0.25, 0.45, 0.3), "chair"});
    objects.push_back({quad(-0.6, 0.9, 0.45, 0.25, 0.25, 0.45, -0.2), "chair"});
    objects.push_back({quad(0.1, -0.5, 0.12, 0.05, 0.05, 0.12, 0.0), "bottle"});
    objects.push_back({quad(-0.8, -0.7, 0.8, 0.4, 0.1, 0.3, 0.8), "tv"});
    objects.push_back({quad(0.2, 1.5, 0.35, 0.2, 0.2, 0.35, 0.0), "potted plant"});
    depth.assign(static_cast<std::size_t>(K.width * K.height), 0.0f);
  }

  Pose pose(int f) const {
    const double a = 0.01 * f;  // ~0.57 degrees per frame
    return look_at(Vec3(3.5 * std::cos(a), 3.5 * std::sin(a), 1.3), Vec3(0, 0, 0.4));
  }

  void render(const Pose& T) {
    // Ray casting per pixel against the floor and each ellipsoid. The
    // per-object terms are hoisted out of the pixel loop (this renderer was
    // 99 % of the suite's time under ASan+UBSan: 200 s).
    struct Prepared {
      Vec3 oo;  // camera centre in the unit-sphere frame of the object
      Mat3 A;   // camera-frame ray -> unit-sphere frame
      double c;
    };
    std::array<Prepared, 16> prep;  // no heap: frame() runs inside allocation counting
    std::size_t n_prep = 0;
    for (const Object& o : objects) {
      if (n_prep == prep.size()) break;
      Prepared& p = prep[n_prep++];
      p.oo = (o.q.R.transpose() * (T.t - o.q.t)).cwiseQuotient(o.q.s);
      p.A = o.q.s.cwiseInverse().asDiagonal() * (o.q.R.transpose() * T.R);
      p.c = p.oo.squaredNorm() - 1;
    }
    const Vec3 Rz = T.R.row(2).transpose();
    for (int v = 0; v < K.height; ++v)
      for (int u = 0; u < K.width; ++u) {
        const Vec3 rc((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
        const double rz = Rz.dot(rc);
        double best = 1e9;
        if (rz < -1e-9) best = -T.t.z() / rz;  // floor z = 0
        for (std::size_t k = 0; k < n_prep; ++k) {
          const Prepared& p = prep[k];
          const Vec3 dd = p.A * rc;
          const double a = dd.squaredNorm(), b = 2 * p.oo.dot(dd);
          const double disc = b * b - 4 * a * p.c;
          if (disc < 0) continue;
          const double l = (-b - std::sqrt(disc)) / (2 * a);
          if (l > 0 && l < best) best = l;
        }
        depth[static_cast<std::size_t>(v * K.width + u)] =
            best < 20 ? static_cast<float>(best) : std::numeric_limits<float>::quiet_NaN();
      }
  }

  /// Fills in (no heap); obj[i] = ground-truth object of detection i.
  void frame(int f, FrameInput* in, int* obj) {
    std::normal_distribution<double> g(0.0, 1.5);
    std::uniform_real_distribution<double> u01(0, 1);
    const Pose T = pose(f);
    in->t_ns = static_cast<std::int64_t>(f) * 33333333;
    in->T_w_c = T;
    in->detections.clear();
    in->up_valid = false;
    for (std::size_t k = 0; k < objects.size(); ++k) {
      Box b;
      if (predict_box(T, objects[k].q, K, &b) != Status::kOk) continue;
      const double r = u01(rng);
      if (r < miss_rate) continue;
      Detection* d = in->detections.emplace_back();
      d->box = b + Box(g(rng), g(rng), g(rng), g(rng));
      d->label.set(objects[k].label);
      d->score = 0.9;
      d->instance = static_cast<std::int32_t>(k);
      obj[in->detections.size() - 1] = static_cast<int>(k);
    }
    if (with_depth) {
      render(T);
      in->depth.kind = DepthView::Kind::kMetresF32;
      in->depth.data = depth.data();
      in->depth.width = K.width;
      in->depth.height = K.height;
      in->depth.stride_bytes = static_cast<std::size_t>(K.width) * sizeof(float);
    } else {
      in->depth = DepthView{};
    }
  }
};

// A stand-in for the solver: keeps each landmark's initial quadric.
struct FakeMap {
  std::array<MapLandmark, cap::kMaxLandmarks> lm{};
  std::size_t n = 0;
  void apply(const FrameInput& in, const FrontendOutput& out) {
    for (std::size_t i = 0; i < out.detections.size(); ++i) {
      const DetectionOutcome& o = out.detections[i];
      if (o.action != DetectionAction::kNewLandmark || n == lm.size()) continue;
      lm[n].id = o.landmark_id;
      lm[n].q = o.init;
      lm[n].label = in.detections[i].label;
      ++n;
    }
    // Like the solver's centroid factor: matched landmarks move towards the
    // measured centroid (depth or triangulated) when there is one.
    for (const DetectionOutcome& o : out.detections) {
      if (o.action != DetectionAction::kMatched || o.centroid_source == CentroidSource::kNone) continue;
      for (std::size_t k = 0; k < n; ++k)
        if (lm[k].id == o.landmark_id) lm[k].q.t += 0.3 * (o.centroid_w - lm[k].q.t);
    }
    for (std::int32_t id : out.pruned) remove(id);
    for (const LandmarkMerge& m : out.merged) remove(m.removed);
  }
  void remove(std::int32_t id) {
    for (std::size_t k = 0; k < n; ++k)
      if (lm[k].id == id) {
        lm[k] = lm[n - 1];
        --n;
        return;
      }
  }
  MapView view() const { return MapView{lm.data(), n}; }
};

struct Stats {
  int switches = 0, impure = 0, new_landmarks = 0, matched = 0, objects_seen = 0;
};

Stats run(Sequence* seq, const FrontendParams& p, const PriorsTable* priors, Frontend* fe, FrameInput* in,
          FrontendOutput* out, FakeMap* map) {
  REQUIRE(fe->init(p, priors, seq->K) == Status::kOk);
  std::map<int, std::int32_t> obj_lm;
  std::map<std::int32_t, std::int32_t> merged_into;
  std::map<std::int32_t, std::set<int>> lm_objs;
  auto resolve = [&](std::int32_t id) {
    while (merged_into.count(id)) id = merged_into[id];
    return id;
  };
  Stats s;
  int obj[cap::kMaxDetections];
  for (int f = 0; f < seq->frames; ++f) {
    seq->frame(f, in, obj);
    REQUIRE(fe->process(*in, map->view(), out) == Status::kOk);
    REQUIRE(out->detections.size() == in->detections.size());
    for (const LandmarkMerge& m : out->merged) merged_into[m.removed] = m.kept;
    for (std::size_t i = 0; i < out->detections.size(); ++i) {
      const DetectionOutcome& o = out->detections[i];
      if (o.action == DetectionAction::kIgnored) continue;
      REQUIRE(o.landmark_id >= 0);
      if (o.action == DetectionAction::kNewLandmark) {
        ++s.new_landmarks;
        REQUIRE(o.init.valid());
      } else {
        ++s.matched;
      }
      const std::int32_t L = resolve(o.landmark_id);
      auto it = obj_lm.find(obj[i]);
      if (it == obj_lm.end()) {
        obj_lm[obj[i]] = L;
      } else if (resolve(it->second) != L) {
        ++s.switches;
        it->second = L;
      }
      lm_objs[L].insert(obj[i]);
    }
    map->apply(*in, *out);
  }
  for (auto& kv : lm_objs)
    if (kv.second.size() > 1) ++s.impure;
  s.objects_seen = static_cast<int>(obj_lm.size());
  return s;
}

/// An RGB-D sequence whose image is cropped on the right (width 640 -> 300, same principal
/// point): objects near the right of the view are cut by the border.
Sequence cropped_rgbd(std::uint32_t seed, int n_frames) {
  Sequence seq(seed, n_frames, true, 0.0);
  seq.K.width = 300;
  seq.depth.assign(static_cast<std::size_t>(seq.K.width * seq.K.height), 0.0f);
  return seq;
}

struct Rig {
  std::unique_ptr<Frontend> fe = std::make_unique<Frontend>();
  std::unique_ptr<FrameInput> in = std::make_unique<FrameInput>();
  std::unique_ptr<FrontendOutput> out = std::make_unique<FrontendOutput>();
  std::unique_ptr<FakeMap> map = std::make_unique<FakeMap>();
};

}  // namespace

TEST_CASE("RGB-D sequence: few identity switches, one landmark per object, floor gravity") {
  Sequence seq(17, 200, true, 0.15);
  Rig r;
  FrontendParams p;
  const Stats s = run(&seq, p, &PriorsTable::builtin_coco80(), r.fe.get(), r.in.get(), r.out.get(), r.map.get());
  INFO("switches " << s.switches << " impure " << s.impure << " new " << s.new_landmarks << " matched "
                   << s.matched);
  REQUIRE(s.objects_seen == 5);
  REQUIRE(s.switches <= 2);
  REQUIRE(s.impure == 0);
  REQUIRE(s.new_landmarks <= 7);
  REQUIRE(s.matched > 600);
  const FrontendCounters& c = r.fe->counters();
  REQUIRE(c.init_depth == static_cast<std::uint64_t>(s.new_landmarks));
  REQUIRE(c.floor_fits >= 1);
  REQUIRE(r.out->gravity_source == GravitySource::kFloorPlane);
  REQUIRE(std::acos(std::fmin(1.0, r.out->up_w.dot(Vec3(0, 0, 1)))) < 2.0 * M_PI / 180.0);
  // Every matched or new detection got its class prior from the table (all are COCO classes).
  for (const DetectionOutcome& o : r.out->detections)
    if (o.action != DetectionAction::kIgnored) REQUIRE(o.prior != nullptr);
  REQUIRE(c.landmarks.confirmed >= 5);
}

TEST_CASE("the same sequence with a broken associator fails the identity check") {
  // Guard that the switch counting can fail: an associator that never matches.
  Sequence seq(17, 200, true, 0.15);
  Rig r;
  FrontendParams p;
  p.assoc_min_weight = 100.0;  // the LSAP never matches a landmark ...
  p.sort_iou_gate = 0.99;      // ... and tracks break every frame
  p.sort_min_hits = 1;
  p.merge_dist_ratio = 0.0;
  const Stats s = run(&seq, p, nullptr, r.fe.get(), r.in.get(), r.out.get(), r.map.get());
  INFO("switches " << s.switches << " impure " << s.impure);
  REQUIRE((s.switches > 2 || s.impure > 0));
}

TEST_CASE("oracle association maps instances to landmarks") {
  Sequence seq(5, 120, true, 0.2);
  Rig r;
  FrontendParams p;
  p.oracle_association = true;
  const Stats s = run(&seq, p, &PriorsTable::builtin_coco80(), r.fe.get(), r.in.get(), r.out.get(), r.map.get());
  REQUIRE(s.switches == 0);
  REQUIRE(s.impure == 0);
  REQUIRE(s.new_landmarks == 5);
  for (std::size_t k = 0; k < r.fe->landmarks().size(); ++k) REQUIRE(r.fe->landmarks()[k].instance >= 0);
}

TEST_CASE("monocular sequence: class-prior initialisation and triangulation") {
  Sequence seq(9, 200, false, 0.1);
  Rig r;
  FrontendParams p;
  p.user_up_w[0] = 0;
  p.user_up_w[1] = 0;
  p.user_up_w[2] = 1;
  const Stats s = run(&seq, p, &PriorsTable::builtin_coco80(), r.fe.get(), r.in.get(), r.out.get(), r.map.get());
  INFO("switches " << s.switches << " impure " << s.impure << " new " << s.new_landmarks);
  const FrontendCounters& c = r.fe->counters();
  REQUIRE(s.objects_seen == 5);
  REQUIRE(s.impure == 0);
  REQUIRE(s.switches <= 3);
  REQUIRE(c.init_depth == 0);
  REQUIRE(c.init_prior + c.init_triangulated + c.init_default_size == static_cast<std::uint64_t>(s.new_landmarks));
  REQUIRE(c.triangulations > 0);
  REQUIRE(r.out->gravity_source == GravitySource::kUser);
  // Without priors: measurement-only sizes, counted.
  Sequence seq2(9, 30, false, 0.0);
  Rig r2;
  const Stats s2 = run(&seq2, p, nullptr, r2.fe.get(), r2.in.get(), r2.out.get(), r2.map.get());
  REQUIRE(s2.new_landmarks >= 4);
  REQUIRE(r2.fe->counters().no_prior == static_cast<std::uint64_t>(s2.new_landmarks));
}

TEST_CASE("ignored detections carry reasons") {
  Rig r;
  FrontendParams p;
  REQUIRE(r.fe->init(p, nullptr, intr()) == Status::kOk);
  FrameInput& in = *r.in;
  in.detections.clear();
  Detection d;
  d.label.set("cup");
  d.score = 0.9;
  d.box = Box(100, 100, 101, 150);  // too thin
  in.detections.push_back(d);
  d.box = Box(100, 100, 150, 150);
  d.score = 0.05;                   // low score
  in.detections.push_back(d);
  d.score = 0.9;
  d.box = Box(0, 100, 50, 150);     // border (and tentative on the first frame)
  in.detections.push_back(d);
  d.box = Box(100, 100, NAN, 150);
  in.detections.push_back(d);
  FakeMap m;
  REQUIRE(r.fe->process(in, m.view(), r.out.get()) == Status::kOk);
  REQUIRE(r.out->detections[0].reason == IgnoreReason::kInvalidBox);
  REQUIRE(r.out->detections[1].reason == IgnoreReason::kLowScore);
  REQUIRE(r.out->detections[2].reason == IgnoreReason::kTentativeTrack);
  REQUIRE(r.out->detections[3].reason == IgnoreReason::kInvalidBox);
  REQUIRE(r.fe->process(in, m.view(), r.out.get()) == Status::kOk);
  REQUIRE(r.out->detections[2].reason == IgnoreReason::kBorder);
  for (const DetectionOutcome& o : r.out->detections) REQUIRE(o.action == DetectionAction::kIgnored);
  REQUIRE(r.fe->counters().ignored == 8);
}

TEST_CASE("Frontend::process does not allocate") {
  Sequence seq(23, 300, true, 0.15);
  Rig r;
  FrontendParams p;
  const PriorsTable* priors = &PriorsTable::builtin_coco80();  // parsed before counting
  REQUIRE(r.fe->init(p, priors, seq.K) == Status::kOk);
  int obj[cap::kMaxDetections];
  long allocs = 0;
  std::size_t total_new = 0;
  for (int f = 0; f < seq.frames; ++f) {
    seq.frame(f, r.in.get(), obj);
    g_allocs = 0;
    g_count = true;
    Eigen::internal::set_is_malloc_allowed(false);
    const Status st = r.fe->process(*r.in, r.map->view(), r.out.get());
    Eigen::internal::set_is_malloc_allowed(true);
    g_count = false;
    allocs += g_allocs.load();
    REQUIRE(st == Status::kOk);
    r.map->apply(*r.in, *r.out);
    for (const DetectionOutcome& o : r.out->detections)
      if (o.action == DetectionAction::kNewLandmark) ++total_new;
  }
  REQUIRE(total_new >= 5);
  REQUIRE(allocs == 0);
  // The counter works: an allocation while counting is seen.
  g_allocs = 0;
  g_count = true;
  auto* v = new std::vector<int>(10);
  g_count = false;
  REQUIRE(g_allocs.load() >= 1);
  delete v;
}

TEST_CASE("sparse RGB-D: objects seen in two frames a second apart are confirmed (full association)") {
  // Two views 0.3 rad (17 degrees, 1 m) of orbit apart, 1 s apart: SORT cannot link the boxes, depth
  // initialises from one view and the second observation confirms.
  Sequence seq(31, 2, true, 0.0);
  Rig r;
  FrontendParams p;
  REQUIRE(r.fe->init(p, &PriorsTable::builtin_coco80(), seq.K) == Status::kOk);
  int obj[cap::kMaxDetections];
  std::set<int> seen[2];
  std::set<std::int32_t> confirmed;
  const int frames[2] = {0, 30};
  for (int k = 0; k < 2; ++k) {
    seq.frame(frames[k], r.in.get(), obj);
    r.in->t_ns = static_cast<std::int64_t>(k) * 1000000000LL;
    for (std::size_t i = 0; i < r.in->detections.size(); ++i) seen[k].insert(obj[i]);
    REQUIRE(r.fe->process(*r.in, r.map->view(), r.out.get()) == Status::kOk);
    r.map->apply(*r.in, *r.out);
    for (std::int32_t id : r.out->confirmed) confirmed.insert(id);
  }
  std::size_t both = 0;
  for (int o : seen[0]) both += seen[1].count(o);
  INFO("objects in both views " << both << ", confirmed " << confirmed.size());
  REQUIRE(both >= 3);
  REQUIRE(confirmed.size() == both);
  // Without depth the same two views confirm nothing (monocular: 10 observations and parallax).
  Sequence mono(31, 2, false, 0.0);
  Rig r2;
  REQUIRE(r2.fe->init(p, &PriorsTable::builtin_coco80(), mono.K) == Status::kOk);
  for (int k = 0; k < 2; ++k) {
    mono.frame(frames[k], r2.in.get(), obj);
    r2.in->t_ns = static_cast<std::int64_t>(k) * 1000000000LL;
    REQUIRE(r2.fe->process(*r2.in, r2.map->view(), r2.out.get()) == Status::kOk);
    r2.map->apply(*r2.in, *r2.out);
    REQUIRE(r2.out->confirmed.empty());
  }
}

TEST_CASE("sparse RGB-D: an object cut by the border in every view initialises from depth") {
  // The image is cropped on the right (width 640 -> 300, same principal point), so some objects are
  // cut by the border in all three views, 1 s apart. With border_init_sparse_depth the depth of the
  // visible part initialises them after the first sparse gap (not in the first frame) and the next
  // view confirms; without it they never enter.
  const int frames[3] = {0, 30, 60};
  std::size_t confirmed_with = 0, confirmed_without = 0, cut_in_all = 0;
  for (bool allow : {true, false}) {
    Sequence seq = cropped_rgbd(31, 3);
    Rig r;
    FrontendParams p;
    p.border_init_sparse_depth = allow;
    REQUIRE(r.fe->init(p, &PriorsTable::builtin_coco80(), seq.K) == Status::kOk);
    int obj[cap::kMaxDetections];
    std::map<int, int> cut;
    std::set<std::int32_t> confirmed;
    std::uint64_t border_inits_first_frame = 0;
    for (int k = 0; k < 3; ++k) {
      seq.frame(frames[k], r.in.get(), obj);
      r.in->t_ns = static_cast<std::int64_t>(k) * 1000000000LL;
      for (std::size_t i = 0; i < r.in->detections.size(); ++i)
        if (box_touches_border(r.in->detections[i].box, seq.K, p.border_margin_px)) ++cut[obj[i]];
      REQUIRE(r.fe->process(*r.in, r.map->view(), r.out.get()) == Status::kOk);
      r.map->apply(*r.in, *r.out);
      for (std::int32_t id : r.out->confirmed) confirmed.insert(id);
      if (k == 0) border_inits_first_frame = r.out->counters.init_border_depth;
    }
    cut_in_all = 0;
    for (const auto& [o, n] : cut) cut_in_all += n == 3 ? 1 : 0;
    (allow ? confirmed_with : confirmed_without) = confirmed.size();
    REQUIRE(border_inits_first_frame == 0);
    if (allow) REQUIRE(r.out->counters.init_border_depth >= cut_in_all);
    else REQUIRE(r.out->counters.init_border_depth == 0);
  }
  INFO("cut in all views " << cut_in_all << ", confirmed with " << confirmed_with << ", without "
                           << confirmed_without);
  REQUIRE(cut_in_all >= 1);
  REQUIRE(confirmed_with >= confirmed_without + cut_in_all);
}

TEST_CASE("RGB-D video: a track cut by the border for border_init_min_hits frames starts, a whole view restarts it") {
  // Cropped image (width 640 -> 300) at 30 Hz: objects move across the right border as the camera
  // orbits. Without border_init_min_hits a cut box never initialises in video; with it a track cut
  // for that many hits starts from the visible part's depth, and the landmark's first whole view
  // restarts it (DetectionOutcome::reinit) with a whole-view initial quadric.
  const int n_frames = 90;
  for (int wait : {0, 6}) {
    Sequence seq = cropped_rgbd(41, n_frames);
    Rig r;
    FrontendParams p;
    p.border_init_min_hits = wait;
    REQUIRE(r.fe->init(p, &PriorsTable::builtin_coco80(), seq.K) == Status::kOk);
    int obj[cap::kMaxDetections];
    std::map<int, int> first_cut_run;   // object -> cut frames before its first whole view (or all)
    std::set<int> seen_whole, started_cut;
    std::set<std::int32_t> cut_landmarks;
    std::uint64_t reinits = 0;
    for (int f = 0; f < n_frames; ++f) {
      seq.frame(f, r.in.get(), obj);
      REQUIRE(r.fe->process(*r.in, r.map->view(), r.out.get()) == Status::kOk);
      r.map->apply(*r.in, *r.out);
      for (std::size_t i = 0; i < r.in->detections.size(); ++i) {
        const DetectionOutcome& o = r.out->detections[i];
        const bool cut = box_touches_border(r.in->detections[i].box, seq.K, p.border_margin_px);
        if (cut && !seen_whole.count(obj[i])) ++first_cut_run[obj[i]];
        if (!cut) seen_whole.insert(obj[i]);
        if (o.action == DetectionAction::kNewLandmark && o.init_cut_by_border) {
          REQUIRE(cut);
          cut_landmarks.insert(o.landmark_id);
          started_cut.insert(obj[i]);
        }
        if (o.reinit) {
          INFO("frame " << f << " object " << obj[i]);
          REQUIRE(o.action == DetectionAction::kMatched);
          REQUIRE_FALSE(cut);
          REQUIRE(cut_landmarks.count(o.landmark_id) == 1);
          REQUIRE(o.init.allFinite());
          // The restart is the whole view's own start: centred on the box's ray.
          Box b;
          REQUIRE(predict_box(r.in->T_w_c, o.init, seq.K, &b) == Status::kOk);
          const Box& m = r.in->detections[i].box;
          CHECK(std::abs(0.5 * (b[0] + b[2]) - 0.5 * (m[0] + m[2])) < 0.25 * (m[2] - m[0]));
          cut_landmarks.erase(o.landmark_id);  // once only
          ++reinits;
        }
      }
    }
    const std::uint64_t border_inits = r.out->counters.init_border_depth;
    REQUIRE(r.out->counters.reinit_whole_view == reinits);
    if (wait == 0) {
      REQUIRE(border_inits == 0);
      REQUIRE(reinits == 0);
      continue;
    }
    // Objects cut for at least `wait` frames before their first whole view (or forever) start cut.
    int long_cut = 0, long_cut_then_whole = 0;
    for (const auto& [o, n] : first_cut_run)
      if (n >= wait + 2) {
        ++long_cut;
        long_cut_then_whole += seen_whole.count(o) ? 1 : 0;
      }
    INFO("long cut " << long_cut << " then whole " << long_cut_then_whole << " border inits " << border_inits
                     << " reinits " << reinits);
    REQUIRE(long_cut >= 1);
    REQUIRE(border_inits >= 1);
    REQUIRE(started_cut.size() == border_inits);
    REQUIRE(long_cut_then_whole >= 1);
    REQUIRE(reinits >= 1);
  }
}
