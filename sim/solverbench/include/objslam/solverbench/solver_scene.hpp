#pragma once
// A small synthetic "office" for the solver's tests and benchmark: ellipsoid
// objects standing on the floor (world z up), a camera (z forward, y down)
// walking a circle at 1.4 m height and sweeping its yaw, boxes = predicted
// boxes of the true quadrics + seeded pixel noise, odometry = true relative
// motion + seeded noise. Header-only, Eigen + core only, deterministic
// (std::mt19937_64 with a fixed seed; the normal draws use Box-Muller so the
// sequence does not depend on the standard library's distributions).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "objslam/core/factors/factors.hpp"
#include "objslam/core/geometry/box.hpp"
#include "objslam/core/solver/solver.hpp"

namespace objslam::solverbench {

struct SceneConfig {
  int num_objects = 30;
  int max_detections = 10;       ///< nearest visible objects per frame
  double box_noise_px = 2.0;
  double odom_noise_trans = 0.005;  ///< m per step
  double odom_noise_rot = 0.002;    ///< rad per step
  double init_noise_trans = 0.15;   ///< landmark initial centroid error (m)
  double init_noise_size = 0.15;    ///< relative semi-axis error
  double init_noise_rot = 0.08;     ///< rad
  double step_m = 0.05;             ///< camera path length per frame
  std::uint64_t seed = 1;
};

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : g_(seed) {}
  double uniform() { return (static_cast<double>(g_() >> 11) + 0.5) * (1.0 / 9007199254740992.0); }
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  double normal() {
    if (have_) {
      have_ = false;
      return spare_;
    }
    const double u1 = uniform(), u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2.0 * M_PI * u2);
    have_ = true;
    return r * std::cos(2.0 * M_PI * u2);
  }
  /// Three draws in a fixed order, z first (x86-64's order; an expression with several draws is evaluated right to left by GCC on x86-64 and left to right on aarch64):
  /// never several draws in one expression.
  Vec3 normal3(double s) {
    const double z = s * normal(), y = s * normal(), x = s * normal();
    return Vec3(x, y, z);
  }
  Vec3 uniform3(double a, double b) {
    const double z = uniform(a, b), y = uniform(a, b), x = uniform(a, b);
    return Vec3(x, y, z);
  }

 private:
  std::mt19937_64 g_;
  bool have_ = false;
  double spare_ = 0;
};

inline Intrinsics scene_intrinsics() {
  Intrinsics K;
  K.fx = 525;
  K.fy = 525;
  K.cx = 319.5;
  K.cy = 239.5;
  K.width = 640;
  K.height = 480;
  return K;
}

inline Mat3 yaw_rotation(double yaw) {
  Mat3 R;
  R << std::cos(yaw), -std::sin(yaw), 0, std::sin(yaw), std::cos(yaw), 0, 0, 0, 1;
  return R;
}

/// Camera at `c` looking horizontally along yaw `a` (world z up).
inline Pose camera_pose(const Vec3& c, double a, double pitch) {
  const Vec3 d(std::cos(a) * std::cos(pitch), std::sin(a) * std::cos(pitch), std::sin(pitch));
  const Vec3 up(0, 0, 1);
  const Vec3 right = d.cross(up).normalized();
  const Vec3 down = d.cross(right);
  Pose T;
  T.R.col(0) = right;
  T.R.col(1) = down;
  T.R.col(2) = d;
  T.t = c;
  return T;
}

struct Observation {
  std::uint32_t object = 0;
  Box box = Box::Zero();
  BoxMask mask;
};

class Scene {
 public:
  explicit Scene(const SceneConfig& cfg) : cfg_(cfg), rng_(cfg.seed), K_(scene_intrinsics()) {
    // Objects: an inner cluster (r < 1.3 m) and an outer ring (3.6..5 m); the
    // camera walks the 2.5 m circle between them.
    for (int i = 0; i < cfg.num_objects; ++i) {
      Quadric q;
      const bool inner = (i % 2) == 0;
      const double r = inner ? rng_.uniform(0.0, 1.4) : rng_.uniform(3.5, 4.5);
      const double th = rng_.uniform(-M_PI, M_PI);
      {  // one draw per statement, z first (Rng::normal3)
        const double sz = rng_.uniform(0.2, 0.6), sy = rng_.uniform(0.15, 0.5), sx = rng_.uniform(0.15, 0.5);
        q.s = Vec3(sx, sy, sz);
      }
      q.R = yaw_rotation(rng_.uniform(-M_PI, M_PI));
      q.t = Vec3(r * std::cos(th), r * std::sin(th), q.s(2));
      objects_.push_back(q);
    }
  }

  const Intrinsics& K() const { return K_; }
  const std::vector<Quadric>& objects() const { return objects_; }

  /// True camera pose of frame f.
  Pose true_pose(int f) const {
    const double R = 2.5;
    const double a = f * cfg_.step_m / R;
    const Vec3 c(R * std::cos(a), R * std::sin(a), 1.4);
    // Look toward the centre, sweeping +-40 degrees around it.
    const double look = a + M_PI + (40.0 * M_PI / 180.0) * std::sin(0.05 * f);
    return camera_pose(c, look, -0.25);
  }

  /// Noisy odometry u_{f-1,f}.
  Pose odometry(int f) {
    const Pose u = true_pose(f - 1).inverse() * true_pose(f);
    Vec6 n;
    n.head<3>() = rng_.normal3(cfg_.odom_noise_trans);
    n.tail<3>() = rng_.normal3(cfg_.odom_noise_rot);
    return se3::retract(u, n);
  }
  Mat6 odometry_sqrt_info() const {
    Mat6 W = Mat6::Zero();
    for (int k = 0; k < 3; ++k) {
      W(k, k) = 1.0 / cfg_.odom_noise_trans;
      W(3 + k, 3 + k) = 1.0 / cfg_.odom_noise_rot;
    }
    return W;
  }

  /// Noisy boxes of the (at most max_detections) nearest visible objects.
  int observe(int f, std::array<Observation, 64>* out) {
    const Pose T = true_pose(f);
    std::array<std::pair<double, int>, 256> cand{};
    int nc = 0;
    for (int i = 0; i < static_cast<int>(objects_.size()) && nc < 256; ++i) {
      Box b;
      if (predict_box(T, objects_[i], K_, &b) != Status::kOk) continue;
      if (!box_valid(b) || (b(2) - b(0)) < 8.0 || (b(3) - b(1)) < 8.0) continue;
      const double z = (T.inverse() * objects_[i].t).z();
      if (z < 0.5 || z > 8.0) continue;
      cand[nc++] = {(objects_[i].t - T.t).norm(), i};
    }
    std::sort(cand.begin(), cand.begin() + nc);
    int n = 0;
    for (int c = 0; c < nc && n < cfg_.max_detections && n < 64; ++c) {
      const int i = cand[c].second;
      Box b;
      predict_box(T, objects_[i], K_, &b);
      Box z = b;
      for (int k = 0; k < 4; ++k) z(k) += cfg_.box_noise_px * rng_.normal();
      z(0) = std::clamp(z(0), 0.0, double(K_.width));
      z(2) = std::clamp(z(2), 0.0, double(K_.width));
      z(1) = std::clamp(z(1), 0.0, double(K_.height));
      z(3) = std::clamp(z(3), 0.0, double(K_.height));
      if (!box_valid(z)) continue;
      Observation& o = (*out)[n++];
      o.object = static_cast<std::uint32_t>(i);
      o.box = z;
      o.mask = border_mask(z, K_, 10.0);
      if (o.mask.count() == 0) --n;
    }
    return n;
  }

  /// A perturbed initial guess of object i.
  Quadric initial_guess(int i) {
    Quadric q = objects_[i];
    q.t += rng_.normal3(cfg_.init_noise_trans);
    for (int k = 0; k < 3; ++k) q.s(k) *= 1.0 + cfg_.init_noise_size * rng_.normal();
    q.s = q.s.cwiseMax(0.05);
    q.R = q.R * so3::Exp(rng_.normal3(cfg_.init_noise_rot));
    return q;
  }

  /// Priors close to the truth (size from the true semi-axes with 10 %
  /// noise; gravity-aligned orientation prior with yaw free).
  LandmarkPriors priors(int i, const FactorParams& fp) {
    const Quadric& q = objects_[i];
    LandmarkPriors p;
    p.use_size = true;
    Vec3 s = q.s;
    for (int k = 0; k < 3; ++k) s(k) *= 1.0 + 0.1 * rng_.normal();
    p.s_hat_sorted = sorted3(s);
    p.size_sigma = fp.k_s * sorted3(q.s) * 0.5;
    p.use_orientation = true;
    p.R_alpha = q.R;
    p.rot_sigma = Vec3(fp.k_x, fp.k_y, fp.k_z);
    p.use_centroid = false;
    return p;
  }

 private:
  SceneConfig cfg_;
  Rng rng_;
  Intrinsics K_;
  std::vector<Quadric> objects_;
};

}  // namespace objslam::solverbench
