// Exact oriented 3-D box IoU.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

#include "objslam/core/geometry/iou3d.hpp"
#include "core_test_util.hpp"

using namespace objslam;
using objslam::test::Rng;

namespace {

Pose at(const Vec3& t, const Mat3& R = Mat3::Identity()) { return Pose{R, t}; }

// Axis-aligned intersection volume (independent closed form).
double aligned_intersection(const Vec3& ca, const Vec3& ha, const Vec3& cb, const Vec3& hb) {
  double v = 1.0;
  for (int k = 0; k < 3; ++k) {
    const double lo = std::fmax(ca(k) - ha(k), cb(k) - hb(k));
    const double hi = std::fmin(ca(k) + ha(k), cb(k) + hb(k));
    v *= std::fmax(0.0, hi - lo);
  }
  return v;
}

bool inside_box(const Pose& T, const Vec3& h, const Vec3& p) {
  const Vec3 l = T.R.transpose() * (p - T.t);
  return std::fabs(l.x()) <= h.x() && std::fabs(l.y()) <= h.y() && std::fabs(l.z()) <= h.z();
}

}  // namespace

TEST_CASE("3-D IoU: identical boxes give 1", "[iou3d]") {
  Rng rng(41);
  for (int i = 0; i < 50; ++i) {
    const Pose A = at(rng.vec(-5, 5), rng.rot());
    const Vec3 h = rng.vec(0.1, 2.0);
    REQUIRE(iou3d(A, h, A, h) == Approx(1.0).epsilon(1e-12));
    // The same box under a symmetry (axes flipped in pairs) too.
    const Pose B = at(A.t, A.R * Vec3(-1, -1, 1).asDiagonal());
    REQUIRE(iou3d(A, h, B, h) == Approx(1.0).epsilon(1e-12));
  }
}

TEST_CASE("3-D IoU: disjoint and touching boxes give 0", "[iou3d]") {
  const Vec3 h(1, 1, 1);
  REQUIRE(iou3d(at(Vec3::Zero()), h, at(Vec3(5, 0, 0)), h) == 0.0);
  REQUIRE(iou3d(at(Vec3::Zero()), h, at(Vec3(2, 0, 0)), h) == 0.0);  // shared face
  REQUIRE(iou3d(at(Vec3::Zero()), h, at(Vec3(2, 2, 2)), h) == 0.0);  // shared corner
  // Rotated boxes that are disjoint though their bounding spheres overlap.
  const Mat3 R45 = so3::Exp(Vec3(0, 0, M_PI / 4));
  REQUIRE(iou3d(at(Vec3::Zero()), h, at(Vec3(1.0 + std::sqrt(2.0) + 1e-9, 0, 0), R45), h) == 0.0);
}

TEST_CASE("3-D IoU: nested boxes give the volume ratio", "[iou3d]") {
  Rng rng(42);
  for (int i = 0; i < 50; ++i) {
    const Pose A = at(rng.vec(-3, 3), rng.rot());
    const Vec3 ha = rng.vec(1.0, 3.0);
    // B strictly inside A: rotated, with its circumsphere inside A's insphere.
    const double r_in = ha.minCoeff();
    const Vec3 hb = rng.vec(0.05, 0.3) * r_in;
    const Vec3 off = rng.vec(-1, 1).normalized() * rng.uni(0.0, r_in - hb.norm());
    const Pose B = at(A * off, rng.rot());
    const double ratio = hb.prod() / ha.prod();
    REQUIRE(iou3d(A, ha, B, hb) == Approx(ratio).epsilon(1e-10));
    REQUIRE(iou3d(B, hb, A, ha) == Approx(ratio).epsilon(1e-10));
    REQUIRE(intersection_volume3d(A, ha, B, hb) == Approx(8.0 * hb.prod()).epsilon(1e-10));
  }
}

TEST_CASE("3-D IoU: axis-aligned overlaps against the closed form", "[iou3d]") {
  Rng rng(43);
  for (int i = 0; i < 200; ++i) {
    const Mat3 R = rng.rot();  // common rotation: still aligned with each other
    const Vec3 ca = rng.vec(-1, 1), cb = rng.vec(-1, 1);
    const Vec3 ha = rng.vec(0.2, 1.5), hb = rng.vec(0.2, 1.5);
    const double inter = aligned_intersection(ca, ha, cb, hb);
    const double expect = inter / (8.0 * ha.prod() + 8.0 * hb.prod() - inter);
    const Vec3 t(0.5, -2, 3);
    REQUIRE(iou3d(at(R * ca + t, R), ha, at(R * cb + t, R), hb) == Approx(expect).margin(1e-12));
  }
}

TEST_CASE("3-D IoU: rotated boxes against a seeded Monte-Carlo estimate", "[iou3d]") {
  Rng rng(44);
  const int N = 200000;
  for (int i = 0; i < 12; ++i) {
    const Pose A = at(rng.vec(-0.5, 0.5), rng.rot());
    const Pose B = at(A.t + rng.vec(-0.8, 0.8), rng.rot());
    const Vec3 ha = rng.vec(0.3, 1.2), hb = rng.vec(0.3, 1.2);
    const double exact = intersection_volume3d(A, ha, B, hb);
    // Fraction of uniform samples of A inside B; std of the estimate of the volume.
    int hits = 0;
    for (int k = 0; k < N; ++k) {
      const double lz = rng.uni(-ha.z(), ha.z()), ly = rng.uni(-ha.y(), ha.y()), lx = rng.uni(-ha.x(), ha.x());  // x86-64's order
      const Vec3 l(lx, ly, lz);
      if (inside_box(B, hb, A * l)) ++hits;
    }
    const double f = double(hits) / N;
    const double va = 8.0 * ha.prod();
    const double est = va * f;
    const double sd = va * std::sqrt(std::fmax(f * (1.0 - f), 1.0 / N) / N);
    INFO("case " << i << " exact " << exact << " mc " << est << " sd " << sd);
    REQUIRE(std::fabs(exact - est) < 5.0 * sd);
    // The IoU follows from the volume; symmetric in its arguments.
    REQUIRE(iou3d(A, ha, B, hb) == Approx(exact / (va + 8.0 * hb.prod() - exact)).margin(1e-12));
    REQUIRE(iou3d(B, hb, A, ha) == Approx(iou3d(A, ha, B, hb)).margin(1e-9));
  }
}

TEST_CASE("3-D IoU: known rotated case and invalid input", "[iou3d]") {
  // Two unit cubes (half 0.5), one rotated 45° about z, same centre:
  // intersection = regular octagon prism, area 2(sqrt2-1) = 0.828427..., height 1.
  const Vec3 h(0.5, 0.5, 0.5);
  const double oct = 2.0 * (std::sqrt(2.0) - 1.0);
  REQUIRE(intersection_volume3d(at(Vec3::Zero()), h, at(Vec3::Zero(), so3::Exp(Vec3(0, 0, M_PI / 4))), h) ==
          Approx(oct).epsilon(1e-12));
  REQUIRE(iou3d(at(Vec3::Zero()), h, at(Vec3::Zero(), so3::Exp(Vec3(0, 0, M_PI / 4))), h) ==
          Approx(oct / (2.0 - oct)).epsilon(1e-12));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  REQUIRE(iou3d(at(Vec3(nan, 0, 0)), h, at(Vec3::Zero()), h) == 0.0);
  REQUIRE(iou3d(at(Vec3::Zero()), Vec3(0, 1, 1), at(Vec3::Zero()), h) == 0.0);
  REQUIRE(iou3d(at(Vec3::Zero()), Vec3(-1, 1, 1), at(Vec3::Zero()), h) == 0.0);
  // Quadric overload.
  Quadric a, b;
  a.s = Vec3(1, 2, 3);
  b = a;
  b.t = Vec3(1, 0, 0);
  REQUIRE(iou3d(a, b) == Approx(aligned_intersection(a.t, a.s, b.t, b.s) /
                                (16.0 * a.s.prod() - aligned_intersection(a.t, a.s, b.t, b.s))));
}
