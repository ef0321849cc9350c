// objslam::System end to end on a generated scene: zero heap allocations
// per frame after init(), determinism, landmarks near the truth, and bad
// input (NaN detections / odometry) never reaching the map.
#define EIGEN_RUNTIME_NO_MALLOC
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <memory>
#include <vector>

#include "objslam/core/geometry/box.hpp"
#include "objslam/core/pipeline/system.hpp"
#include "objslam/solverbench/alloc_hook.hpp"
#include "objslam/solverbench/solver_scene.hpp"

using namespace objslam;

namespace {

const char* kLabels[] = {"chair", "potted plant", "suitcase", "tv", "couch"};

struct FrameData {
  std::vector<Detection> dets;
  Pose odom;  // absolute odometry T_w_c (here: the truth)
};

/// The test scene: 12 objects, placed by `seed`.
solverbench::SceneConfig scene_config(std::uint64_t seed) {
  solverbench::SceneConfig cfg;
  cfg.num_objects = 12;
  cfg.seed = seed;
  return cfg;
}

std::vector<FrameData> make_frames(int n, std::uint64_t seed) {
  solverbench::Scene scene(scene_config(seed));
  solverbench::Rng rng(seed + 7);
  std::vector<FrameData> frames;
  for (int f = 0; f < n; ++f) {
    FrameData fd;
    fd.odom = scene.true_pose(f);
    for (std::size_t j = 0; j < scene.objects().size(); ++j) {
      Box b;
      if (predict_box(fd.odom, scene.objects()[j], scene.K(), &b) != Status::kOk) continue;
      if (box_area(b) < 200) continue;
      Detection d;
      // One draw per statement, in x86-64's order (solverbench::Rng::normal3).
      const double n3 = rng.normal() * 1.5, n2 = rng.normal() * 1.5, n1 = rng.normal() * 1.5, n0 = rng.normal() * 1.5;
      d.box = b + Box(n0, n1, n2, n3);
      d.label.set(kLabels[j % 5]);
      d.score = 0.9;
      d.instance = static_cast<std::int32_t>(j);
      fd.dets.push_back(d);
    }
    frames.push_back(fd);
  }
  return frames;
}

SystemInput input_of(const FrameData& fd, int f) {
  SystemInput in;
  in.t_ns = 1'000'000'000LL + static_cast<std::int64_t>(f) * 33'333'333LL;
  in.detections = fd.dets.data();
  in.num_detections = fd.dets.size();
  in.odom_valid = true;
  in.odom_T_w_c = fd.odom;
  in.odom_cov = Mat6::Identity() * 1e-6;
  return in;
}

SystemConfig mono_config() {
  SystemConfig cfg;
  cfg.use_depth = false;
  cfg.gravity_given = true;  // the scene's world is z-up; said explicitly, as --gravity does
  cfg.gravity_up_world = Vec3(0, 0, 1);
  return cfg;
}

bool map_finite(const System& s) {
  LandmarkInfo li;
  for (std::size_t i = 0; i < s.num_landmarks(); ++i)
    if (s.landmark(i, &li) && !li.q.allFinite()) return false;
  return s.current_pose().allFinite();
}

}  // namespace

TEST_CASE("System: no heap allocation per frame after init", "[system][alloc]") {
  const auto frames = make_frames(300, 3);
  auto sys = std::make_unique<System>();
  REQUIRE(sys->init(mono_config(), solverbench::scene_intrinsics(), nullptr) == Status::kOk);
  // Flat depth image (3 m) to also run the depth path: box statistics,
  // depth initialisation and the floor-plane gravity search.
  std::vector<float> depth(640 * 480, 3.0f);
  SystemConfig cfg_d;
  cfg_d.params.factor.k_d = 0.0;  // the depth path without per-keyframe depth terms
  auto sys_d = std::make_unique<System>();
  REQUIRE(sys_d->init(cfg_d, solverbench::scene_intrinsics(), nullptr) == Status::kOk);
  // And with the per-keyframe depth terms on (centroid and surface depth
  // observations: the central patch's median, the ray-quadric entry).
  SystemConfig cfg_t;
  cfg_t.params.factor.k_c = 0.5;
  cfg_t.params.factor.k_d = 0.1;
  auto sys_t = std::make_unique<System>();
  REQUIRE(sys_t->init(cfg_t, solverbench::scene_intrinsics(), nullptr) == Status::kOk);

  long news = 0, mallocs = 0;
  for (int f = 0; f < static_cast<int>(frames.size()); ++f) {
    SystemInput in = input_of(frames[f], f);
    SystemInput in_d = in;
    in_d.depth.kind = DepthView::Kind::kMetresF32;
    in_d.depth.data = depth.data();
    in_d.depth.width = 640;
    in_d.depth.height = 480;
    in_d.depth.stride_bytes = 640 * sizeof(float);
    g_news = 0;
    g_mallocs = 0;
    g_counting = true;
    Eigen::internal::set_is_malloc_allowed(false);
    sys->track_and_associate(in);
    sys->optimize();
    sys_d->track_and_associate(in_d);
    sys_d->optimize();
    sys_t->track_and_associate(in_d);
    sys_t->optimize();
    Eigen::internal::set_is_malloc_allowed(true);
    g_counting = false;
    news += g_news;
    mallocs += g_mallocs;
  }
  g_counting = true;
  sys->finish();
  g_counting = false;
  REQUIRE(sys->counters().keyframes > 20);
  REQUIRE(sys->counters().landmarks_created >= 5);
  REQUIRE(sys_t->counters().depth_observations > 0);
  REQUIRE(sys_t->counters().centroid_observations > 0);
  REQUIRE(news == 0);
  REQUIRE(mallocs == 0);
  REQUIRE(g_news == 0);
}

TEST_CASE("System: landmarks converge near the true objects (monocular, true odometry)", "[system]") {
  solverbench::Scene scene(scene_config(5));
  const auto frames = make_frames(400, 5);
  auto sys = std::make_unique<System>();
  REQUIRE(sys->init(mono_config(), scene.K(), nullptr) == Status::kOk);
  for (int f = 0; f < static_cast<int>(frames.size()); ++f) {
    REQUIRE(sys->track_and_associate(input_of(frames[f], f)) == Status::kOk);
    sys->optimize();
  }
  sys->finish();
  // Every confirmed landmark lies near some true object; most objects are found.
  int confirmed = 0, near = 0;
  std::vector<bool> found(scene.objects().size(), false);
  LandmarkInfo li;
  for (std::size_t i = 0; i < sys->num_landmarks(); ++i) {
    if (!sys->landmark(i, &li) || !li.confirmed) continue;
    ++confirmed;
    double best = 1e9;
    std::size_t bj = 0;
    for (std::size_t j = 0; j < scene.objects().size(); ++j) {
      const double d = (scene.objects()[j].t - li.q.t).norm();
      if (d < best) {
        best = d;
        bj = j;
      }
    }
    if (best < 0.5) {
      ++near;
      found[bj] = true;
    }
  }
  int nfound = 0;
  for (bool b : found) nfound += b;
  INFO("confirmed " << confirmed << " near " << near << " found " << nfound);
  REQUIRE(confirmed >= 6);
  REQUIRE(near >= confirmed * 3 / 4);
  REQUIRE(nfound >= 6);
}

TEST_CASE("System: same inputs give bit-identical maps", "[system][determinism]") {
  const auto frames = make_frames(150, 9);
  std::unique_ptr<System> s[2] = {std::make_unique<System>(), std::make_unique<System>()};
  for (auto& sys : s) {
    REQUIRE(sys->init(mono_config(), solverbench::scene_intrinsics(), nullptr) == Status::kOk);
    for (int f = 0; f < static_cast<int>(frames.size()); ++f) {
      sys->track_and_associate(input_of(frames[f], f));
      sys->optimize();
    }
    sys->finish();
  }
  REQUIRE(s[0]->num_landmarks() == s[1]->num_landmarks());
  REQUIRE(s[0]->num_landmarks() > 0);
  LandmarkInfo a, b;
  for (std::size_t i = 0; i < s[0]->num_landmarks(); ++i) {
    REQUIRE(s[0]->landmark(i, &a) == s[1]->landmark(i, &b));
    REQUIRE(a.id == b.id);
    REQUIRE(a.q.t == b.q.t);
    REQUIRE(a.q.s == b.q.s);
    REQUIRE(a.q.R == b.q.R);
  }
  REQUIRE(s[0]->current_pose().t == s[1]->current_pose().t);
}

TEST_CASE("System: NaN detections and lost odometry never reach the map", "[system][faults]") {
  auto frames = make_frames(120, 11);
  const double nan = std::nan("");
  for (int f = 0; f < 120; f += 7) {
    if (!frames[f].dets.empty()) frames[f].dets[0].box(1) = nan;
    Detection d;
    d.box = Box(10, 10, std::numeric_limits<double>::infinity(), 50);
    d.label.set("chair");
    d.score = 0.9;
    frames[f].dets.push_back(d);
  }
  auto sys = std::make_unique<System>();
  REQUIRE(sys->init(mono_config(), solverbench::scene_intrinsics(), nullptr) == Status::kOk);
  for (int f = 0; f < 120; ++f) {
    SystemInput in = input_of(frames[f], f);
    if (f % 13 == 5) in.odom_valid = false;                   // odometry lost
    if (f % 17 == 3) in.odom_T_w_c.t = Vec3(nan, 0, 0);        // corrupt odometry
    sys->track_and_associate(in);
    sys->optimize();
    REQUIRE(map_finite(*sys));
  }
  sys->finish();
  REQUIRE(map_finite(*sys));
  REQUIRE(sys->counters().odometry_lost > 0);
  REQUIRE(sys->num_landmarks() > 0);
}

namespace {

/// Near and far z-depth at which the camera ray `d` (camera frame, z = 1)
/// enters and leaves the true ellipsoid q; false where it misses.
bool ray_hits(const Pose& T_w_c, const Quadric& q, const Vec3& d, double* z_near, double* z_far) {
  const Vec3 inv_s = q.s.cwiseInverse();
  const Vec3 a = inv_s.cwiseProduct(q.R.transpose() * (T_w_c.t - q.t));
  const Vec3 b = inv_s.cwiseProduct(q.R.transpose() * (T_w_c.R * d));
  const double A = b.squaredNorm(), B = a.dot(b), C = a.squaredNorm() - 1.0;
  const double disc = B * B - A * C;
  if (disc < 0) return false;
  *z_near = (-B - std::sqrt(disc)) / A;
  *z_far = (-B + std::sqrt(disc)) / A;
  return *z_near > 0;
}

/// The depth image of frame `fd` inside its detections' boxes (0, invalid,
/// elsewhere): the nearest true surface, except in the central patch of the
/// boxes of object `see_through`, where the sensor sees a surface near that
/// object's back through it (a chair's open back, a plant's leaves): inside
/// the object's depth range, far behind its front surface.
void render_depth(const solverbench::Scene& scene, const FrameData& fd, int see_through, std::vector<float>* img) {
  const int W = 640, H = 480;
  img->assign(static_cast<std::size_t>(W * H), 0.0f);
  const Intrinsics& K = scene.K();
  // Each object's true box (2 px margin), so that a pixel tests only the
  // objects that can cover it; outside the central patches every other pixel
  // is left invalid (the depth statistics need no more): the test stays
  // short under sanitizers and qemu.
  std::vector<Box> tb(scene.objects().size());
  std::vector<bool> in_view(scene.objects().size(), false);
  for (std::size_t j = 0; j < scene.objects().size(); ++j)
    in_view[j] = predict_box(fd.odom, scene.objects()[j], K, &tb[j]) == Status::kOk;
  for (const Detection& det : fd.dets) {
    const Box& b = det.box;
    const double cu = 0.5 * (b[0] + b[2]), cv = 0.5 * (b[1] + b[3]);
    const double hu = 0.2 * (b[2] - b[0]), hv = 0.2 * (b[3] - b[1]);
    for (int v = std::max(0, static_cast<int>(b[1])); v < std::min(H, static_cast<int>(b[3]) + 1); ++v)
      for (int u = std::max(0, static_cast<int>(b[0])); u < std::min(W, static_cast<int>(b[2]) + 1); ++u) {
        const bool centre = std::abs(u - cu) <= hu && std::abs(v - cv) <= hv;
        if (!centre && ((u | v) & 1)) continue;
        const Vec3 d((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
        double best = 0;
        for (std::size_t j = 0; j < scene.objects().size(); ++j) {
          const Box& o = tb[j];
          if (!in_view[j] || u < o[0] - 2 || u > o[2] + 2 || v < o[1] - 2 || v > o[3] + 2) continue;
          double zn = 0, zf = 0;
          if (!ray_hits(fd.odom, scene.objects()[j], d, &zn, &zf)) continue;
          const double z = (static_cast<int>(j) == see_through && centre) ? zn + 0.9 * (zf - zn) : zn;
          if (best == 0 || z < best) best = z;
        }
        (*img)[static_cast<std::size_t>(v * W + u)] = static_cast<float>(best);
      }
  }
}

/// Runs the systems s[0..n) on the frames, each with the depth render_depth
/// draws for it.
void run_rendered(const solverbench::Scene& scene, const std::vector<FrameData>& frames, int see_through,
                  std::unique_ptr<System>* s, int n) {
  std::vector<float> depth;
  for (int f = 0; f < static_cast<int>(frames.size()); ++f) {
    render_depth(scene, frames[f], see_through, &depth);
    SystemInput in = input_of(frames[f], f);
    in.depth.kind = DepthView::Kind::kMetresF32;
    in.depth.data = depth.data();
    in.depth.width = 640;
    in.depth.height = 480;
    in.depth.stride_bytes = 640 * sizeof(float);
    for (int k = 0; k < n; ++k) {
      REQUIRE(s[k]->track_and_associate(in) == Status::kOk);
      s[k]->optimize();
    }
  }
}

}  // namespace

TEST_CASE("System: the surface gate keeps a surface seen through the object out", "[system][depth]") {
  solverbench::Scene scene(scene_config(3));
  const auto frames = make_frames(150, 3);
  const int see_through = 0;
  // [0]: only the range gate (the landmark's whole depth range), [1]: the
  // gate on the predicted surface (FactorParams::depth_gate_sigma).
  std::unique_ptr<System> s[2] = {std::make_unique<System>(), std::make_unique<System>()};
  for (int k = 0; k < 2; ++k) {
    SystemConfig cfg;
    cfg.gravity_given = true;
    cfg.gravity_up_world = Vec3(0, 0, 1);
    cfg.params.factor.k_d = 0.1;
    cfg.params.factor.depth_gate_sigma = k == 0 ? 0.0 : 3.0;
    REQUIRE(s[k]->init(cfg, scene.K(), nullptr) == Status::kOk);
  }
  run_rendered(scene, frames, see_through, s, 2);
  double err[2] = {-1, -1};
  for (int k = 0; k < 2; ++k) {
    s[k]->finish();
    REQUIRE(map_finite(*s[k]));
    LandmarkInfo li;
    for (std::size_t i = 0; i < s[k]->num_landmarks(); ++i)
      if (s[k]->landmark(i, &li) && li.confirmed && li.label == Label(kLabels[see_through % 5])) {
        const double e = (li.q.t - scene.objects()[see_through].t).norm();
        if (err[k] < 0 || e < err[k]) err[k] = e;
      }
  }
  const SystemCounters& c0 = s[0]->counters();
  const SystemCounters& c1 = s[1]->counters();
  INFO("range gate: " << c0.depth_observations << " used, " << c0.depth_observations_gated << " gated, error " << err[0]
                      << " m; surface gate: " << c1.depth_observations << " used, " << c1.depth_observations_gated
                      << " gated, error " << err[1] << " m");
  REQUIRE(err[0] >= 0);
  REQUIRE(err[1] >= 0);
  // The true surfaces of the other objects pass the surface gate ...
  REQUIRE(c1.depth_observations > 100);
  // ... the surface midway through object 0 does not, but the range gate lets it in.
  REQUIRE(c1.depth_observations_gated > c0.depth_observations_gated + 5);
  // Let in, it pulls the landmark back along the rays; kept out, the landmark stays.
  REQUIRE(err[1] < 0.5 * err[0]);
  REQUIRE(err[1] < 0.1);
}

TEST_CASE("System: surface depth terms only where the run uses a size prior", "[system][depth]") {
  // FactorParams::depth_obs_sized: the term is for landmarks whose size prior
  // is in use (System::size_prior_in_use): the prior modes full and size take
  // it, orientation (a table entry, but its size off) and none do not.
  solverbench::Scene scene(scene_config(3));
  const auto frames = make_frames(40, 3);
  const PriorMode modes[4] = {PriorMode::kFull, PriorMode::kSize, PriorMode::kOrientation, PriorMode::kNone};
  std::unique_ptr<System> s[4];
  for (int k = 0; k < 4; ++k) {
    s[k] = std::make_unique<System>();
    SystemConfig cfg;
    cfg.gravity_given = true;
    cfg.gravity_up_world = Vec3(0, 0, 1);
    cfg.priors = modes[k];
    cfg.params.factor.k_d = 0.1;
    REQUIRE(s[k]->init(cfg, scene.K(), nullptr) == Status::kOk);
  }
  run_rendered(scene, frames, -1, s, 4);
  std::uint64_t used[4], offered[4];
  for (int k = 0; k < 4; ++k) {
    REQUIRE(map_finite(*s[k]));
    used[k] = s[k]->counters().depth_observations;
    offered[k] = used[k] + s[k]->counters().depth_observations_gated;
    // Every mode has its depth centroids from the same boxes: the runs differ
    // in the rule, not in what they saw.
    REQUIRE(s[k]->counters().landmarks_created > 0);
  }
  INFO("depth terms used (gated): full " << used[0] << " (" << offered[0] - used[0] << "), size " << used[1] << " ("
                                          << offered[1] - used[1] << "), orientation " << used[2] << " ("
                                          << offered[2] - used[2] << "), none " << used[3]);
  CHECK(used[0] > 20);
  CHECK(used[1] > 20);
  CHECK(offered[2] == 0);
  CHECK(offered[3] == 0);
}
