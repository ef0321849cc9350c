// Box Kalman filter: predict/update against the hand-derived closed forms of a
// 1-D constant-velocity filter (the four box coordinates are decoupled).
#include <catch2/catch.hpp>

#include "objslam/core/frontend/kalman.hpp"

using objslam::Box;
using objslam::BoxKalman;

TEST_CASE("kalman predict and update follow the closed forms") {
  const double sp = 3.0, sv = 2.0, qp = 0.5, qv = 0.25, r = 1.5;
  BoxKalman kf;
  const Box b0(100, 50, 140, 130);  // cx 120, cy 90, w 40, h 80
  REQUIRE(kf.init(b0, sp, sv, qp, qv, r) == objslam::Status::kOk);
  REQUIRE(kf.state()[0] == 120.0);
  REQUIRE(kf.state()[3] == 80.0);

  const double a = sp * sp, b = sv * sv;
  const double dt = 2.0;
  kf.predict(dt);
  // P' = [[a + dt^2 b + dt qp^2, dt b], [dt b, b + dt qv^2]], x' = (p + dt v, v) with v = 0.
  const double p00 = a + dt * dt * b + dt * qp * qp, p01 = dt * b, p11 = b + dt * qv * qv;
  for (int i = 0; i < 4; ++i) {
    REQUIRE(kf.covariance()(i, i) == Approx(p00).epsilon(1e-12));
    REQUIRE(kf.covariance()(i, i + 4) == Approx(p01).epsilon(1e-12));
    REQUIRE(kf.covariance()(i + 4, i + 4) == Approx(p11).epsilon(1e-12));
    for (int j = 0; j < 8; ++j)
      if (j != i && j != i + 4) REQUIRE(kf.covariance()(i, j) == 0.0);
  }
  REQUIRE(kf.box().isApprox(b0));

  // Update with a box shifted by (6, -4), width +2, height -2.
  const Box z(105, 44, 147, 122);  // cx 126, cy 83, w 42, h 78
  REQUIRE(kf.update(z) == objslam::Status::kOk);
  const double S = p00 + r * r;
  const double k0 = p00 / S, k1 = p01 / S;
  const double innov[4] = {6.0, -7.0, 2.0, -2.0};
  const double x0[4] = {120.0, 90.0, 40.0, 80.0};
  for (int i = 0; i < 4; ++i) {
    REQUIRE(kf.state()[i] == Approx(x0[i] + k0 * innov[i]).epsilon(1e-12));
    REQUIRE(kf.state()[i + 4] == Approx(k1 * innov[i]).epsilon(1e-12));
    REQUIRE(kf.covariance()(i, i) == Approx((1 - k0) * p00).epsilon(1e-12));
    REQUIRE(kf.covariance()(i, i + 4) == Approx((1 - k0) * p01).epsilon(1e-12));
    REQUIRE(kf.covariance()(i + 4, i + 4) == Approx(p11 - k1 * p01).epsilon(1e-12));
  }
}

TEST_CASE("kalman tracks a box moving at constant velocity") {
  BoxKalman kf;
  REQUIRE(kf.init(Box(0, 0, 20, 20), 5, 10, 0.1, 0.1, 0.5) == objslam::Status::kOk);
  for (int k = 1; k <= 30; ++k) {
    kf.predict(1.0);
    const double x = 3.0 * k;
    REQUIRE(kf.update(Box(x, 0.5 * k, x + 20, 0.5 * k + 20)) == objslam::Status::kOk);
  }
  REQUIRE(kf.state()[4] == Approx(3.0).margin(0.05));
  REQUIRE(kf.state()[5] == Approx(0.5).margin(0.05));
  kf.predict(1.0);
  REQUIRE(kf.box()[0] == Approx(93.0).margin(0.2));
}

TEST_CASE("kalman refuses bad boxes and keeps sizes positive") {
  BoxKalman kf;
  REQUIRE(kf.init(Box(10, 10, 5, 20), 1, 1, 1, 1, 1) == objslam::Status::kInvalidInput);
  REQUIRE(kf.init(Box(0, 0, 4, 4), 1, 1, 1, 1, 1) == objslam::Status::kOk);
  REQUIRE(kf.update(Box(0, 0, NAN, 3)) == objslam::Status::kInvalidInput);
  // A shrinking box: after many predictions the size stays >= 1 px.
  for (int k = 0; k < 5; ++k) {
    kf.predict();
    REQUIRE(kf.update(Box(0, 0, 4.0 - 0.7 * k, 4.0 - 0.7 * k)) == objslam::Status::kOk);
  }
  for (int k = 0; k < 50; ++k) kf.predict();
  REQUIRE(kf.state()[2] >= 1.0);
  REQUIRE(kf.state()[3] >= 1.0);
  REQUIRE(kf.box().allFinite());
}
