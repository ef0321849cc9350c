// Gravity: floor-plane RANSAC on a synthetic depth image, accelerometer mean.
#include <catch2/catch.hpp>

#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "objslam/core/frontend/gravity.hpp"
#include "core_test_util.hpp"

using namespace objslam;

namespace {

Mat3 rot_x(double a) { return so3::Exp(Vec3(a, 0, 0)); }
Mat3 rot_z(double a) { return so3::Exp(Vec3(0, 0, a)); }

// Camera looking along world +x (world z up), then pitched down and rolled.
Pose camera(double pitch_down, double roll, double yaw, double height) {
  Mat3 R0;
  R0.col(0) = Vec3(0, -1, 0);
  R0.col(1) = Vec3(0, 0, -1);
  R0.col(2) = Vec3(1, 0, 0);
  Pose T;
  T.R = rot_z(yaw) * R0 * rot_x(-pitch_down) * so3::Exp(Vec3(0, 0, roll));
  T.t = Vec3(0.3, -0.2, height);
  return T;
}

// Floor z = 0 and a wall x = wall_x (world); z-depth of the nearest hit.
std::vector<float> render(const Intrinsics& K, const Pose& T, double wall_x, std::mt19937* rng, double noise,
                          double nan_fraction) {
  std::vector<float> d(static_cast<std::size_t>(K.width * K.height), 0.0f);
  std::normal_distribution<double> g(0.0, noise);
  std::uniform_real_distribution<double> u01(0, 1);
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u) {
      const Vec3 rc((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
      const Vec3 rw = T.R * rc;
      double best = 1e9;
      if (rw.z() < -1e-9) best = std::fmin(best, -T.t.z() / rw.z());
      if (rw.x() > 1e-9) best = std::fmin(best, (wall_x - T.t.x()) / rw.x());
      float val = 0.0f;
      if (best < 50.0) val = static_cast<float>(best + g(*rng));
      if (u01(*rng) < nan_fraction) val = (u % 2) ? NAN : 0.0f;
      d[static_cast<std::size_t>(v * K.width + u)] = val;
    }
  return d;
}

Intrinsics intr() { return objslam::test::small_K(300); }

DepthView view(const std::vector<float>& d, const Intrinsics& K) { return objslam::test::metres_view(d.data(), K); }

double angle_deg(const Vec3& a, const Vec3& b) {
  return std::acos(std::fmin(1.0, a.normalized().dot(b.normalized()))) * 180.0 / M_PI;
}

}  // namespace

TEST_CASE("floor-plane gravity on a synthetic depth image with a wall and holes") {
  const Intrinsics K = intr();
  FrontendParams p;
  auto fg = std::make_unique<FloorGravity>();
  std::mt19937 rng(3);
  int n_ok = 0;
  for (int k = 0; k < 6; ++k) {
    const Pose T = camera(0.35 + 0.03 * k, 0.06 * (k - 3), 0.4 * k, 1.2 + 0.1 * k);
    // Wall 3-4 m ahead: it covers a large part of the image and must not be chosen.
    const auto d = render(K, T, 3.0 + 0.2 * k, &rng, 0.003, 0.1);
    INFO("view " << k);
    Vec3 up = Vec3::Zero();
    FloorFit fit;
    const Status st = fg->estimate(view(d, K), K, T, p, &up, &fit);
    REQUIRE(st == Status::kOk);
    REQUIRE(up.allFinite());
    REQUIRE(angle_deg(up, Vec3(0, 0, 1)) < 1.0);
    // The fitted offset is the camera height.
    REQUIRE(fit.offset == Approx(T.t.z()).margin(0.03));
    ++n_ok;
  }
  REQUIRE(n_ok == 6);
}

TEST_CASE("floor-plane gravity is deterministic and refuses a scene without floor") {
  const Intrinsics K = intr();
  FrontendParams p;
  auto fg = std::make_unique<FloorGravity>();
  std::mt19937 rng(5);
  const Pose T = camera(0.4, 0.1, 0.0, 1.4);
  const auto d = render(K, T, 3.0, &rng, 0.005, 0.05);
  Vec3 a, b;
  REQUIRE(fg->estimate(view(d, K), K, T, p, &a) == Status::kOk);
  REQUIRE(fg->estimate(view(d, K), K, T, p, &b) == Status::kOk);
  REQUIRE(a == b);
  // Looking straight at the wall, camera level and high up: no floor in view.
  const Pose Tw = camera(-0.05, 0.0, 0.0, 30.0);
  const auto dw = render(K, Tw, 1.5, &rng, 0.002, 0.0);
  REQUIRE(fg->estimate(view(dw, K), K, Tw, p, &a) == Status::kNotFound);
  // All-invalid depth.
  std::vector<float> bad(static_cast<std::size_t>(K.width * K.height), NAN);
  REQUIRE(fg->estimate(view(bad, K), K, T, p, &a) == Status::kNotFound);
}

TEST_CASE("accelerometer gravity and the estimator's preference order") {
  const Pose T = camera(0.3, 0.1, 1.0, 1.0);
  // Specific force at rest: +9.81 along world up, expressed in the camera frame, plus noise.
  std::mt19937 rng(1);
  std::normal_distribution<double> g(0, 0.2);
  std::vector<Vec3> s;
  for (int i = 0; i < 50; ++i) s.push_back(T.R.transpose() * Vec3(0, 0, 9.81) + Vec3(g(rng), g(rng), g(rng)));
  Vec3 up;
  REQUIRE(gravity_from_accel(s.data(), s.size(), T, &up) == Status::kOk);
  REQUIRE(angle_deg(up, Vec3(0, 0, 1)) < 0.5);
  REQUIRE(gravity_from_accel(s.data(), 0, T, &up) == Status::kInvalidInput);

  FrontendParams p;
  p.user_up_w[0] = 0;
  p.user_up_w[1] = 1;
  p.user_up_w[2] = 0;
  auto est = std::make_unique<GravityEstimator>();
  GravitySource src = GravitySource::kNone;
  REQUIRE(est->up(p, &src) == Vec3(0, 1, 0));
  REQUIRE(src == GravitySource::kUser);
  const Intrinsics K = intr();
  const auto d = render(K, T, 4.0, &rng, 0.003, 0.0);
  REQUIRE(est->add_floor(view(d, K), K, T, p) == Status::kOk);
  REQUIRE(angle_deg(est->up(p, &src), Vec3(0, 0, 1)) < 1.0);
  REQUIRE(src == GravitySource::kFloorPlane);
  est->add_accel(s[0], T);
  est->up(p, &src);
  REQUIRE(src == GravitySource::kAccelerometer);
  REQUIRE_FALSE(est->want_floor(p));
}
