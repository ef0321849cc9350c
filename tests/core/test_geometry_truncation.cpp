// Truncated boxes against an independent reference: dense sampling of the
// ellipse boundary, refined by bisection (border crossings of the in-image
// set) and golden-section search (extremes of x or y inside the image).
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "objslam/core/geometry/box.hpp"
#include "objslam/core/geometry/conic.hpp"
#include "core_test_util.hpp"

using namespace objslam;
using objslam::test::Rng;

namespace {

constexpr double kTolPx = 1e-6;

bool in_image(const Vec2& p, double W, double H) { return p.x() >= 0 && p.y() >= 0 && p.x() <= W && p.y() <= H; }

// Reference box of (ellipse ∩ image) from the parametric boundary.
// Returns false when no boundary point is in the image and no corner inside.
bool reference_box(const Ellipse2& e, double W, double H, Box* out, int* n_cross) {
  const int N = 4096;
  std::vector<Vec2> pts;
  std::vector<double> th(N);
  std::vector<bool> in(N);
  for (int i = 0; i < N; ++i) {
    th[i] = 2.0 * M_PI * i / N;
    in[i] = in_image(e.point(th[i]), W, H);
    if (in[i]) pts.push_back(e.point(th[i]));
  }
  *n_cross = 0;
  for (int i = 0; i < N; ++i) {
    const int j = (i + 1) % N;
    if (in[i] == in[j]) continue;
    ++*n_cross;
    double a = th[i], b = th[j] + (j == 0 ? 2.0 * M_PI : 0.0);  // a: in[i], b: in[j]
    const bool in_a = in[i];
    for (int it = 0; it < 200; ++it) {
      const double m = 0.5 * (a + b);
      if (m == a || m == b) break;
      if (in_image(e.point(m), W, H) == in_a) a = m; else b = m;
    }
    pts.push_back(e.point(in_a ? a : b));  // the in-image end, on the border to ~1e-13 px
  }
  // Local extremes of x and y among the samples, refined by golden section.
  for (int dim = 0; dim < 2; ++dim) {
    for (int sgn = -1; sgn <= 1; sgn += 2) {
      auto f = [&](double t) { return sgn * e.point(t)(dim); };  // minimise
      for (int i = 0; i < N; ++i) {
        const int ip = (i + N - 1) % N, in_ = (i + 1) % N;
        if (!(f(th[i]) <= f(th[ip]) && f(th[i]) <= f(th[in_]))) continue;
        double a = th[i] - 2.0 * M_PI / N, b = th[i] + 2.0 * M_PI / N;
        const double g = 0.5 * (std::sqrt(5.0) - 1.0);
        double c = b - g * (b - a), d = a + g * (b - a);
        for (int it = 0; it < 120; ++it) {
          if (f(c) < f(d)) b = d; else a = c;
          c = b - g * (b - a);
          d = a + g * (b - a);
        }
        const Vec2 p = e.point(0.5 * (a + b));
        if (in_image(p, W, H)) pts.push_back(p);
      }
    }
  }
  for (const double X : {0.0, W}) {
    for (const double Y : {0.0, H}) {
      if (e.contains(Vec2(X, Y))) pts.push_back(Vec2(X, Y));
    }
  }
  if (pts.empty()) return false;
  Box b(1e300, 1e300, -1e300, -1e300);
  for (const Vec2& p : pts) {
    b(0) = std::fmin(b(0), p.x());
    b(1) = std::fmin(b(1), p.y());
    b(2) = std::fmax(b(2), p.x());
    b(3) = std::fmax(b(3), p.y());
  }
  *out = b;
  return true;
}

using objslam::test::ref_K;

}  // namespace

TEST_CASE("truncated 2-D ellipses agree with refined dense sampling to 1e-6 px", "[geometry][truncation]") {
  Rng rng(21);
  const double W = 640, H = 480;
  int one = 0, two = 0, more = 0, inside = 0, outside = 0;
  for (int i = 0; i < 400; ++i) {
    Ellipse2 e;
    const double ang = rng.uni(0, M_PI);
    const double ry = rng.uni(20, 500), rx = rng.uni(20, 500);  // one draw per statement, x86-64's order
    const Vec2 r(rx, ry);
    const double cy = rng.uni(-300, 780), cx = rng.uni(-300, 940);
    const Mat3 C = ellipse_dual_conic(Vec2(cx, cy), ang, r);
    REQUIRE(dual_conic_to_ellipse(C, &e) == Status::kOk);
    Box ref, got;
    int n_cross = 0;
    const bool have = reference_box(e, W, H, &ref, &n_cross);
    const Status st = truncated_ellipse_box(e, int(W), int(H), &got);
    if (!have) {
      REQUIRE(st == Status::kOutsideImage);
      ++outside;
      continue;
    }
    REQUIRE(st == Status::kOk);
    INFO("case " << i << " crossings " << n_cross << "\nref " << ref.transpose() << "\ngot " << got.transpose());
    REQUIRE((got - ref).cwiseAbs().maxCoeff() < kTolPx);
    // Which borders cut the ellipse (tangent box beyond the border).
    Box full;
    REQUIRE(dual_conic_bounds(C, &full) == Status::kOk);
    const int cut = int(full(0) < 0) + int(full(1) < 0) + int(full(2) > W) + int(full(3) > H);
    if (cut == 0) ++inside;
    if (cut == 1) ++one;
    if (cut == 2) ++two;
    if (cut > 2) ++more;
  }
  REQUIRE(inside > 5);
  REQUIRE(one > 20);
  REQUIRE(two > 20);
  REQUIRE(more > 5);
  REQUIRE(outside > 5);
}

TEST_CASE("an ellipse covering the whole image gives the whole image", "[geometry][truncation]") {
  Ellipse2 e;
  e.c = Vec2(320, 240);
  e.A = 1e6 * Eigen::Matrix2d::Identity();
  Box b;
  REQUIRE(truncated_ellipse_box(e, 640, 480, &b) == Status::kOk);
  REQUIRE((b - Box(0, 0, 640, 480)).cwiseAbs().maxCoeff() == 0.0);
}

TEST_CASE("projected quadrics cut by one and by two borders agree with sampling", "[geometry][truncation]") {
  const Intrinsics K = ref_K();
  Rng rng(22);
  int one = 0, two = 0;
  for (int i = 0; i < 400; ++i) {
    Pose T;
    T.R = rng.rot();
    T.t = rng.vec(-2, 2);
    const double z = rng.uni(1.5, 5.0);
    const double u = rng.uni(-100, 740), v = rng.uni(-100, 580);
    Quadric q;
    q.R = rng.rot();
    q.t = T * Vec3((u - K.cx) / K.fx * z, (v - K.cy) / K.fy * z, z);
    q.s = rng.vec(0.2, 1.2);
    Box got, full;
    const Status st = predict_box(T, q, K, &got);
    if (st == Status::kBehindCamera || st == Status::kCameraInside) continue;
    Mat3 C;
    REQUIRE(project_quadric(T, q, K, &C) == Status::kOk);
    Ellipse2 e;
    REQUIRE(dual_conic_to_ellipse(C, &e) == Status::kOk);
    Box ref;
    int n_cross = 0;
    if (!reference_box(e, K.width, K.height, &ref, &n_cross)) {
      REQUIRE(st == Status::kOutsideImage);
      continue;
    }
    REQUIRE(st == Status::kOk);
    INFO("case " << i << "\nref " << ref.transpose() << "\ngot " << got.transpose());
    REQUIRE((got - ref).cwiseAbs().maxCoeff() < kTolPx);
    REQUIRE(predict_box_untruncated(T, q, K, &full) == Status::kOk);
    const int cut = int(full(0) < 0) + int(full(1) < 0) + int(full(2) > K.width) + int(full(3) > K.height);
    if (cut == 1) ++one;
    if (cut == 2) ++two;
  }
  REQUIRE(one > 20);
  REQUIRE(two > 10);
}

TEST_CASE("no phantom border intersections near tangency (gtsam_quadrics #23)", "[geometry][truncation]") {
  // Ellipses that come within 1e-7 px of a border without reaching it keep
  // their own tangent box; ones just outside the image are outside.
  for (const double gap : {1e-7, 1e-4, 0.5}) {
    for (int side = 0; side < 4; ++side) {
      Ellipse2 e;
      e.A << 900.0, 300.0, 300.0, 400.0;  // half-widths 30, 20
      const double hx = 30.0, hy = 20.0;
      e.c = Vec2(320, 240);
      if (side == 0) e.c.x() = hx + gap;
      if (side == 1) e.c.y() = hy + gap;
      if (side == 2) e.c.x() = 640 - hx - gap;
      if (side == 3) e.c.y() = 480 - hy - gap;
      Box b;
      REQUIRE(truncated_ellipse_box(e, 640, 480, &b) == Status::kOk);
      const Box full(e.c.x() - hx, e.c.y() - hy, e.c.x() + hx, e.c.y() + hy);
      INFO("gap " << gap << " side " << side);
      REQUIRE((b - full).cwiseAbs().maxCoeff() < 1e-9);
      // Mirror it just outside the image: nothing is visible.
      if (side == 0) e.c.x() = -hx - gap;
      if (side == 1) e.c.y() = -hy - gap;
      if (side == 2) e.c.x() = 640 + hx + gap;
      if (side == 3) e.c.y() = 480 + hy + gap;
      REQUIRE(truncated_ellipse_box(e, 640, 480, &b) == Status::kOutsideImage);
    }
  }
}
