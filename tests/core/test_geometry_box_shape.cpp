// Box-shaped landmarks (QuadricShape::kBox): containment, bounds and depth
// range against the eight corners, the predicted image box against an
// independent polygon clip of the projected corners, and its Jacobians
// against central differences.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "objslam/core/geometry/box.hpp"
#include "objslam/core/geometry/conic.hpp"
#include "box_test_util.hpp"
#include "core_test_util.hpp"

using namespace objslam;
using objslam::test::jacobian_error;
using objslam::test::Rng;

namespace {

Intrinsics K640() { return objslam::test::pinhole(520.0, 525.0, 319.5, 239.5, 640, 480); }

std::array<Vec3, 8> corners(const Quadric& q) {
  std::array<Vec3, 8> c;
  for (int i = 0; i < 8; ++i) {
    const Vec3 sg((i & 1) ? 1.0 : -1.0, (i & 2) ? 1.0 : -1.0, (i & 4) ? 1.0 : -1.0);
    c[static_cast<std::size_t>(i)] = q.t + q.R * q.s.cwiseProduct(sg);
  }
  return c;
}

Vec2 project(const Pose& T, const Intrinsics& K, const Vec3& pw) {
  const Vec3 pc = T.R.transpose() * (pw - T.t);
  return Vec2(K.fx * pc(0) / pc(2) + K.cx, K.fy * pc(1) / pc(2) + K.cy);
}

double cross2(const Vec2& o, const Vec2& a, const Vec2& b) {
  return (a(0) - o(0)) * (b(1) - o(1)) - (a(1) - o(1)) * (b(0) - o(0));
}

// Reference: convex hull of the projected corners (monotone chain), clipped by
// the image rectangle (Sutherland-Hodgman), then its bounding box. false when
// the clipped polygon is empty.
bool reference_box(const Pose& T, const Quadric& q, const Intrinsics& K, Box* out) {
  std::vector<Vec2> p;
  for (const Vec3& c : corners(q)) p.push_back(project(T, K, c));
  std::sort(p.begin(), p.end(), [](const Vec2& a, const Vec2& b) { return a(0) < b(0) || (a(0) == b(0) && a(1) < b(1)); });
  std::vector<Vec2> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross2(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross2(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  // Clip against x >= 0, x <= W, y >= 0, y <= H.
  for (int side = 0; side < 4; ++side) {
    const int c = side % 2;
    const double lim = side < 2 ? 0.0 : (c == 0 ? K.width : K.height);
    const auto in = [&](const Vec2& v) { return side < 2 ? v(c) >= lim : v(c) <= lim; };
    std::vector<Vec2> o;
    for (std::size_t i = 0; i < h.size(); ++i) {
      const Vec2& a = h[i];
      const Vec2& b = h[(i + 1) % h.size()];
      if (in(a)) o.push_back(a);
      if (in(a) != in(b)) o.push_back(a + (b - a) * ((lim - a(c)) / (b(c) - a(c))));
    }
    h = o;
    if (h.empty()) return false;
  }
  Box b;
  b << 1e300, 1e300, -1e300, -1e300;
  for (const Vec2& v : h) {
    b(0) = std::min(b(0), v(0));
    b(1) = std::min(b(1), v(1));
    b(2) = std::max(b(2), v(0));
    b(3) = std::max(b(3), v(1));
  }
  if (!(b(2) > b(0)) || !(b(3) > b(1))) return false;
  *out = b;
  return true;
}

// A box-shaped landmark in front of a random camera, its centre at pixel
// (u, v) and depth z.
void random_box_scene(Rng& rng, const Intrinsics& K, double u, double v, double z, Pose* T, Quadric* q) {
  T->R = rng.rot();
  T->t = rng.vec(-2, 2);
  q->shape = QuadricShape::kBox;
  q->R = rng.rot();
  q->t = *T * Vec3((u - K.cx) / K.fx * z, (v - K.cy) / K.fy * z, z);
  q->s = rng.vec(0.1, 0.8);
}

}  // namespace

TEST_CASE("a box contains, bounds and spans in depth exactly what its corners do", "[geometry][boxshape]") {
  Rng rng(31);
  for (int i = 0; i < 100; ++i) {
    Quadric q;
    q.shape = QuadricShape::kBox;
    q.R = rng.rot();
    q.t = rng.vec(-3, 3);
    q.s = rng.vec(0.1, 1.0);
    const auto c = corners(q);
    Vec3 lo, hi;
    q.bounds(&lo, &hi);
    Vec3 clo = c[0], chi = c[0];
    for (const Vec3& p : c) clo = clo.cwiseMin(p), chi = chi.cwiseMax(p);
    REQUIRE((lo - clo).cwiseAbs().maxCoeff() < 1e-12);
    REQUIRE((hi - chi).cwiseAbs().maxCoeff() < 1e-12);
    Pose T;
    T.R = rng.rot();
    T.t = rng.vec(-3, 3);
    double zmin = 0, zmax = 0;
    depth_range(T, q, &zmin, &zmax);
    double cmin = 1e300, cmax = -1e300;
    for (const Vec3& p : c) {
      const double z = (T.R.transpose() * (p - T.t))(2);
      cmin = std::min(cmin, z);
      cmax = std::max(cmax, z);
    }
    REQUIRE(std::fabs(zmin - cmin) < 1e-12);
    REQUIRE(std::fabs(zmax - cmax) < 1e-12);
    // A corner pulled 1 % inwards is inside; 1 % outwards is not. The
    // ellipsoid of the same axes does not contain the inward one.
    REQUIRE(q.contains(q.t + 0.99 * (c[3] - q.t)));
    REQUIRE_FALSE(q.contains(q.t + 1.01 * (c[3] - q.t)));
    Quadric e = q;
    e.shape = QuadricShape::kEllipsoid;
    REQUIRE_FALSE(e.contains(q.t + 0.99 * (c[3] - q.t)));
    // The tangent step keeps the shape.
    Vec9 d = Vec9::Constant(0.01);
    REQUIRE(retract(q, d).shape == QuadricShape::kBox);
  }
}

TEST_CASE("a box's image box is that of its projected corners, cut by the image", "[geometry][boxshape]") {
  const Intrinsics K = K640();
  Rng rng(32);
  int inside = 0, cut = 0, corner = 0, wider = 0;
  for (int i = 0; i < 600; ++i) {
    Pose T;
    Quadric q;
    const double z_ = rng.uni(1.0, 6.0), v_ = rng.uni(-150, 630), u_ = rng.uni(-150, 790);  // x86-64's order
    random_box_scene(rng, K, u_, v_, z_, &T, &q);
    Box got, full;
    const Status st = predict_box(T, q, K, &got);
    if (st == Status::kBehindCamera || st == Status::kCameraInside) continue;
    Box ref;
    if (!reference_box(T, q, K, &ref)) {
      REQUIRE(st == Status::kOutsideImage);
      continue;
    }
    REQUIRE(st == Status::kOk);
    INFO("case " << i << "\nref " << ref.transpose() << "\ngot " << got.transpose());
    REQUIRE((got - ref).cwiseAbs().maxCoeff() < 1e-6);
    REQUIRE(predict_box_untruncated(T, q, K, &full) == Status::kOk);
    const int n_cut = int(full(0) < 0) + int(full(1) < 0) + int(full(2) > K.width) + int(full(3) > K.height);
    if (n_cut == 0) {
      ++inside;
      REQUIRE((full - got).cwiseAbs().maxCoeff() < 1e-9);
    } else {
      ++cut;
    }
    if (got(0) == 0.0 && got(1) == 0.0) ++corner;  // the image corner (0, 0) is inside the box's image
    // The inscribed ellipsoid's box is never wider.
    Quadric e = q;
    e.shape = QuadricShape::kEllipsoid;
    Box eb;
    if (predict_box_untruncated(T, e, K, &eb) == Status::kOk) {
      REQUIRE(eb(0) >= full(0) - 1e-9);
      REQUIRE(eb(2) <= full(2) + 1e-9);
      if ((full(2) - full(0)) > 1.05 * (eb(2) - eb(0))) ++wider;
    }
  }
  REQUIRE(inside > 50);
  REQUIRE(cut > 50);
  REQUIRE(corner > 0);
  REQUIRE(wider > 50);
}

TEST_CASE("box-shaped image box Jacobians match central differences", "[geometry][boxshape][jacobian]") {
  const Intrinsics K = K640();
  Rng rng(33);
  int inside = 0, truncated = 0;
  for (int i = 0; i < 400; ++i) {
    Pose T;
    Quadric q;
    const double z_ = rng.uni(1.5, 6.0), v_ = rng.uni(-150, 630), u_ = rng.uni(-150, 790);  // x86-64's order
    random_box_scene(rng, K, u_, v_, z_, &T, &q);
    Box b, full;
    if (predict_box(T, q, K, &b) != Status::kOk) continue;
    REQUIRE(predict_box_untruncated(T, q, K, &full) == Status::kOk);
    // Away from a corner crossing the border (the box has a kink there).
    bool near_switch = false;
    for (const Vec3& c : corners(q)) {
      const Vec2 p = project(T, K, c);
      if (std::fabs(p(0)) < 1e-3 || std::fabs(p(0) - K.width) < 1e-3 || std::fabs(p(1)) < 1e-3 ||
          std::fabs(p(1) - K.height) < 1e-3)
        near_switch = true;
    }
    if (near_switch) continue;
    const int n_cut = int(full(0) < 0) + int(full(1) < 0) + int(full(2) > K.width) + int(full(3) > K.height);
    if (n_cut == 0) ++inside;
    else ++truncated;
    REQUIRE(jacobian_error(T, q, K, false) < 1e-6);
    INFO("case " << i << " cut " << n_cut);
    REQUIRE(jacobian_error(T, q, K, true) < 1e-6);
  }
  REQUIRE(inside > 30);
  REQUIRE(truncated > 30);
}
