// Quadric projection, predicted box and its Jacobians, degenerate inputs.
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include "objslam/core/factors/box_factor.hpp"
#include "objslam/core/geometry/box.hpp"
#include "objslam/core/geometry/conic.hpp"
#include "objslam/core/geometry/quadric.hpp"
#include "box_test_util.hpp"
#include "core_test_util.hpp"
#include "test_support.hpp"

using namespace objslam;
using objslam::test::numeric_jacobian;
using objslam::test::rel_err;
using objslam::test::Rng;

namespace {

using objslam::test::ref_K;

Pose cam_at(const Vec3& c) {
  Pose T;
  T.t = c;
  return T;
}

Quadric sphere(const Vec3& t, double r) {
  Quadric q;
  q.t = t;
  q.s = Vec3::Constant(r);
  return q;
}

// A random quadric in front of a random camera, centre projecting near the
// image point (u, v) (pixels) at depth z.
void random_scene(Rng& rng, const Intrinsics& K, double u, double v, double z, Pose* T, Quadric* q) {
  T->R = rng.rot();
  T->t = rng.vec(-2, 2);
  const Vec3 pc((u - K.cx) / K.fx * z, (v - K.cy) / K.fy * z, z);
  q->R = rng.rot();
  q->t = (*T) * pc;
  q->s = rng.vec(0.2, 1.0);
}

using objslam::test::jacobian_error;

}  // namespace

// ---------------------------------------------------------------------------
// Reference values: /work/shared/reference/quadric-projection.md, taken from
// gtsam_quadrics' unit tests (testQuadricCamera.cpp, testBoundingBoxFactor.cpp,
// testDualConic.cpp, testConstrainedDualQuadric.cpp; BSD-3, QUT). The numbers
// are hard-coded below; this case checks that the file still states them.
TEST_CASE("reference file states the values hard-coded in this suite", "[geometry][reference]") {
  OBJSLAM_REQUIRE_SHARED();
  const std::string path = objslam::test::shared_dir() + "/reference/quadric-projection.md";
  std::ifstream in(path);
  if (!in) {
    WARN("skipped: " << path << " is absent");
    return;
  }
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  for (const char* v : {"2.181975e6", "90915.625", "212.83482", "134.38447", "119.18447", "44.2, 10.8, 46.2, 16.8",
                        "x [1.1, 2.9], y [2.0, 4.0], z [-5.2, -3.0]", "(0,0,20)"}) {
    INFO(v);
    REQUIRE(text.find(v) != std::string::npos);
  }
}

TEST_CASE("reference 1: unit sphere seen from (0,0,-5)", "[geometry][reference]") {
  const Intrinsics K = ref_K();
  Mat3 C;
  REQUIRE(project_quadric(cam_at(Vec3(0, 0, -5)), sphere(Vec3::Zero(), 1.0), K, &C) == Status::kOk);
  Mat3 ref_raw;
  ref_raw << 2.181975e6, 1.8432e6, 7680, 1.8432e6, 1.106775e6, 5760, 7680, 5760, 24;
  ref_raw *= -1.0;
  REQUIRE((C - ref_raw).cwiseAbs().maxCoeff() < 1e-6);
  Mat3 ref_n;
  ref_n << 90915.625, 76800, 320, 76800, 46115.625, 240, 320, 240, 1;
  REQUIRE(((C / C(2, 2)) - ref_n).cwiseAbs().maxCoeff() < 1e-9);
  Box b;
  REQUIRE(predict_box(cam_at(Vec3(0, 0, -5)), sphere(Vec3::Zero(), 1.0), K, &b) == Status::kOk);
  const Box ref(212.83482, 132.83482, 427.16518, 347.16518);
  REQUIRE((b - ref).cwiseAbs().maxCoeff() < 1e-5);  // reference has 5 decimals
  // and the closed form 320/240 -+ 525/sqrt(24)
  const double h = 525.0 / std::sqrt(24.0);
  REQUIRE((b - Box(320 - h, 240 - h, 320 + h, 240 + h)).cwiseAbs().maxCoeff() < 1e-9);
}

TEST_CASE("reference 2: unit sphere from (0,0,-3) and the box residual", "[geometry][reference]") {
  const Intrinsics K = ref_K();
  Box b;
  REQUIRE(predict_box(cam_at(Vec3(0, 0, -3)), sphere(Vec3::Zero(), 1.0), K, &b) == Status::kOk);
  REQUIRE((b - Box(134.38447, 54.38447, 505.61553, 425.61553)).cwiseAbs().maxCoeff() < 1e-5);
  FactorParams p;
  p.sigma_px = 1.0;
  p.sigma_rel = 0.0;  // the reference's residual is in pixels
  p.box_kernel = RobustKernel::kNone;
  BoxEval e;
  const Box measured(15.2, 18.5, 120.5, 230.2);
  REQUIRE(eval_box(cam_at(Vec3(0, 0, -3)), sphere(Vec3::Zero(), 1.0), K, measured, BoxMask{}, p, &e) == Status::kOk);
  // Our residual is b - β; the reference states β - b.
  REQUIRE((-e.r - Vec4(119.18447, 35.88447, 385.11553, 195.41553)).cwiseAbs().maxCoeff() < 1e-5);
  REQUIRE(e.cost == Approx(0.5 * e.r.squaredNorm()));
}

TEST_CASE("reference 3: 2-D dual conic bounds and classification", "[geometry][reference]") {
  const Mat3 C = ellipse_dual_conic(Vec2(45.2, 13.8), 0.0, Vec2(1, 3));
  Box b;
  REQUIRE(dual_conic_bounds(C, &b) == Status::kOk);
  REQUIRE((b - Box(44.2, 10.8, 46.2, 16.8)).cwiseAbs().maxCoeff() < 1e-12);
  REQUIRE(classify_dual_conic(Vec3(1, 1, -1).asDiagonal()) == ConicKind::kEllipse);
  REQUIRE(classify_dual_conic(Vec3(1, 1, 0).asDiagonal()) == ConicKind::kDegenerate);
  // [[0,0,4],[0,1,0],[4,0,-1]]: the reference says "not degenerate, not an
  // ellipse". We agree it is not degenerate but DISAGREE on the second part:
  // it is the real ellipse centred (-4, 0) with radii (4, 1), which passes
  // through the origin; gtsam_quadrics' isEllipse divides the point conic by its
  // C22, which is exactly 0 for such an ellipse, and the NaN fails its test.
  Mat3 M;
  M << 0, 0, 4, 0, 1, 0, 4, 0, -1;
  REQUIRE(classify_dual_conic(M) == ConicKind::kEllipse);
  const Mat3 E = ellipse_dual_conic(Vec2(-4, 0), 0.0, Vec2(4, 1));
  REQUIRE(((E / E(2, 2)) - (M / M(2, 2))).cwiseAbs().maxCoeff() < 1e-12);
  // Hyperbola (one negative radius^2) and a non-finite matrix.
  REQUIRE(classify_dual_conic(Vec3(1, -1, -1).asDiagonal()) == ConicKind::kOther);
  Mat3 N = M;
  N(0, 0) = std::numeric_limits<double>::quiet_NaN();
  REQUIRE(classify_dual_conic(N) == ConicKind::kDegenerate);
  REQUIRE(dual_conic_bounds(N, &b) == Status::kInvalidInput);
}

TEST_CASE("reference 4: quadric 3-D bounds and matrices", "[geometry][reference]") {
  Quadric q;
  q.t = Vec3(2, 3, -4.1);
  q.s = Vec3(0.9, 1.0, 1.1);
  Vec3 lo, hi;
  q.bounds(&lo, &hi);
  REQUIRE((lo - Vec3(1.1, 2.0, -5.2)).cwiseAbs().maxCoeff() < 1e-12);
  REQUIRE((hi - Vec3(2.9, 4.0, -3.0)).cwiseAbs().maxCoeff() < 1e-12);
  Quadric c = q;
  c.t.setZero();
  REQUIRE((c.dual() - Vec4(0.81, 1.0, 1.21, -1).asDiagonal().toDenseMatrix()).cwiseAbs().maxCoeff() < 1e-15);
  // The point quadric is the inverse of the dual one (up to scale), and
  // contains() agrees with its sign.
  Rng rng(4);
  for (int i = 0; i < 50; ++i) {
    Quadric r;
    r.R = rng.rot();
    r.t = rng.vec(-3, 3);
    r.s = rng.vec(0.2, 2.0);
    const Mat4 P = r.matrix() * r.dual();
    REQUIRE((P / P(0, 0) - Mat4::Identity()).cwiseAbs().maxCoeff() < 1e-9);
    const Vec3 x = r.t + rng.vec(-2, 2);
    const Vec4 xh(x.x(), x.y(), x.z(), 1.0);
    REQUIRE(r.contains(x) == (xh.dot(r.matrix() * xh) <= 0.0));
    // Rotated bounds: every surface point lies inside, and the support is tight.
    r.bounds(&lo, &hi);
    double best_hi = -1e9;
    for (int k = 0; k < 2000; ++k) {
      const Vec3 dir = rng.vec(-1, 1).normalized();
      const Vec3 p = r.t + r.R * r.s.cwiseProduct(dir);
      REQUIRE(((p - lo).minCoeff() >= -1e-12));
      REQUIRE(((hi - p).minCoeff() >= -1e-12));
      best_hi = std::fmax(best_hi, p.x());
    }
    REQUIRE(best_hi > hi.x() - 0.15 * r.s.maxCoeff());
  }
}

TEST_CASE("reference 5: behind camera and camera inside", "[geometry][reference]") {
  const Intrinsics K = ref_K();
  Quadric q;
  q.t = Vec3(0, 0, 20);
  q.s = Vec3(1, 2, 3);
  Box b;
  REQUIRE(predict_box(cam_at(Vec3(0, 0, 3)), q, K, &b) == Status::kOk);
  const Box sentinel(1, 2, 3, 4);
  b = sentinel;
  REQUIRE(predict_box(cam_at(Vec3(0, 0, 30)), q, K, &b) == Status::kBehindCamera);
  REQUIRE(b == sentinel);  // untouched on error
  // Crossing the camera plane z = 0 (camera beside the quadric, outside it).
  REQUIRE(predict_box(cam_at(Vec3(5, 0, 20)), q, K, &b) == Status::kBehindCamera);
  REQUIRE(predict_box(cam_at(Vec3(5, 0, 17.01)), q, K, &b) == Status::kBehindCamera);
  REQUIRE(predict_box(cam_at(Vec3(0.5, 0, 16.5)), q, K, &b) == Status::kOk);
  b = sentinel;
  const Quadric u = sphere(Vec3::Zero(), 1.0);
  REQUIRE(u.contains(Vec3(0.1, 0.1, 0.1)));
  REQUIRE_FALSE(u.contains(Vec3(3, 3, 3)));
  REQUIRE(u.contains(Vec3(0, 0, 1)));
  REQUIRE(predict_box(cam_at(Vec3(0.1, 0.1, 0.1)), u, K, &b) == Status::kCameraInside);
  REQUIRE(predict_box(cam_at(Vec3(0, 0, -1)), u, K, &b) == Status::kCameraInside);
  REQUIRE(b == sentinel);
}

TEST_CASE("invalid inputs return kInvalidInput and no NaN", "[geometry][degenerate]") {
  const Intrinsics K = ref_K();
  const Pose T = cam_at(Vec3(0, 0, -5));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const Box sentinel(1, 2, 3, 4);
  auto status = [&](const Pose& Tp, const Quadric& qp, const Intrinsics& Kp) {
    Box b = sentinel;
    Eigen::Matrix<double, 4, 6> Jx = Eigen::Matrix<double, 4, 6>::Constant(7);
    Eigen::Matrix<double, 4, 9> Jq = Eigen::Matrix<double, 4, 9>::Constant(7);
    const Status st = predict_box(Tp, qp, Kp, &b, &Jx, &Jq);
    REQUIRE(b == sentinel);
    REQUIRE(Jx.allFinite());
    REQUIRE(Jq.allFinite());
    return st;
  };
  for (const double bad : {0.0, -1.0, 1e-9, 1e6, nan, inf}) {
    Quadric q = sphere(Vec3::Zero(), 1.0);
    q.s(1) = bad;
    INFO(bad);
    REQUIRE(status(T, q, K) == Status::kInvalidInput);
  }
  Quadric q = sphere(Vec3::Zero(), 1.0);
  q.t(0) = nan;
  REQUIRE(status(T, q, K) == Status::kInvalidInput);
  q = sphere(Vec3::Zero(), 1.0);
  q.R(0, 1) = 0.3;  // not a rotation
  REQUIRE(status(T, q, K) == Status::kInvalidInput);
  Pose Tn = T;
  Tn.t(2) = inf;
  REQUIRE(status(Tn, sphere(Vec3::Zero(), 1.0), K) == Status::kInvalidInput);
  Tn = T;
  Tn.R(2, 2) = nan;
  REQUIRE(status(Tn, sphere(Vec3::Zero(), 1.0), K) == Status::kInvalidInput);
  Intrinsics Kb = K;
  Kb.fx = 0;
  REQUIRE(status(T, sphere(Vec3::Zero(), 1.0), Kb) == Status::kInvalidInput);
  Kb = K;
  Kb.width = 0;
  REQUIRE(status(T, sphere(Vec3::Zero(), 1.0), Kb) == Status::kInvalidInput);
  Kb = K;
  Kb.cy = nan;
  REQUIRE(status(T, sphere(Vec3::Zero(), 1.0), Kb) == Status::kInvalidInput);
  // A measured box with NaN: the factor refuses it.
  BoxEval e;
  e.cost = 123;
  REQUIRE(eval_box(T, sphere(Vec3::Zero(), 1.0), K, Box(nan, 0, 10, 10), BoxMask{}, FactorParams{}, &e) ==
          Status::kInvalidInput);
  REQUIRE(e.cost == 123);
}

TEST_CASE("outside image and boxes entirely off the image", "[geometry][degenerate]") {
  const Intrinsics K = ref_K();
  Box b;
  // Well in front but projecting far to the right of the image.
  REQUIRE(predict_box(cam_at(Vec3(0, 0, -5)), sphere(Vec3(10, 0, 0), 1.0), K, &b) == Status::kOutsideImage);
  // Near an image corner the ellipse's tangent box can overlap the image
  // while the ellipse itself does not: kOutsideImage exactly when dense
  // sampling finds no boundary point in the image and the corner is outside.
  // 2-D: circle centre (-8,-8) radius 10, box [-18,-18,2,2], corner at 11.3.
  Ellipse2 e2;
  e2.c = Vec2(-8, -8);
  e2.A = 100.0 * Eigen::Matrix2d::Identity();
  REQUIRE(truncated_ellipse_box(e2, 640, 480, &b) == Status::kOutsideImage);
  e2.c = Vec2(-6, -6);  // now the corner (0,0) is inside: box [0,0,2,2]
  REQUIRE(truncated_ellipse_box(e2, 640, 480, &b) == Status::kOk);
  REQUIRE((b - Box(0, 0, -6 + std::sqrt(64.0), -6 + std::sqrt(64.0))).cwiseAbs().maxCoeff() < 1e-12);
  // 3-D, with a narrow field of view so the sphere images almost as a circle.
  Intrinsics Kn = K;
  Kn.fx = Kn.fy = 5000;
  const double rpx = 5000.0 / std::sqrt(24.0);  // pixel radius of a unit sphere at distance 5 on axis
  int overlap_but_outside = 0, seen = 0;
  for (double off = 0.4 * rpx; off <= 1.3 * rpx; off += 0.01 * rpx) {
    const Vec3 dir((-off - 320) / 5000, (-off - 240) / 5000, 1.0);
    const Quadric q = sphere(dir.normalized() * 5.0, 1.0);
    Mat3 C;
    REQUIRE(project_quadric(Pose{}, q, Kn, &C) == Status::kOk);
    Ellipse2 e;
    REQUIRE(dual_conic_to_ellipse(C, &e) == Status::kOk);
    bool any = e.contains(Vec2(0, 0));
    for (int i = 0; i < 20000 && !any; ++i) {
      const Vec2 p = e.point(2.0 * M_PI * i / 20000.0);
      any = p.x() >= 0 && p.y() >= 0 && p.x() <= Kn.width && p.y() <= Kn.height;
    }
    Box full;
    REQUIRE(predict_box_untruncated(Pose{}, q, Kn, &full) == Status::kOk);
    const Status st = predict_box(Pose{}, q, Kn, &b);
    REQUIRE(st == (any ? Status::kOk : Status::kOutsideImage));
    if (!any && full(2) > 1.0 && full(3) > 1.0) ++overlap_but_outside;
    ++seen;
  }
  REQUIRE(seen > 80);
  REQUIRE(overlap_but_outside > 3);
}

TEST_CASE("border mask masks the sides within the margin", "[geometry][box]") {
  const Intrinsics K = ref_K();
  const double m = 10.0;
  BoxMask k = border_mask(Box(100, 100, 200, 200), K, m);
  REQUIRE(k.count() == 4);
  k = border_mask(Box(0, 5, 640, 300), K, m);
  REQUIRE_FALSE(k.use[0]);
  REQUIRE_FALSE(k.use[1]);
  REQUIRE_FALSE(k.use[2]);
  REQUIRE(k.use[3]);
  k = border_mask(Box(10.5, 9.99, 629.4, 470.0), K, m);
  REQUIRE(k.use[0]);
  REQUIRE_FALSE(k.use[1]);
  REQUIRE(k.use[2]);
  REQUIRE_FALSE(k.use[3]);
  // The factor zeroes masked rows.
  BoxEval e;
  FactorParams p;
  const Pose T = cam_at(Vec3(0.3, 0, -3));
  REQUIRE(eval_box(T, sphere(Vec3::Zero(), 1.0), K, Box(0, 60, 500, 420), border_mask(Box(0, 60, 500, 420), K, m), p,
                   &e) == Status::kOk);
  REQUIRE(e.r(0) == 0.0);
  REQUIRE(e.J_x.row(0).isZero());
  REQUIRE(e.J_q.row(0).isZero());
  REQUIRE(e.r(1) != 0.0);
}

TEST_CASE("2-D box IoU", "[geometry][box]") {
  const Box a(0, 0, 10, 10);
  REQUIRE(box_iou(a, a) == Approx(1.0));
  REQUIRE(box_iou(a, Box(5, 0, 15, 10)) == Approx(50.0 / 150.0));
  REQUIRE(box_iou(a, Box(10, 0, 20, 10)) == 0.0);
  REQUIRE(box_iou(a, Box(2, 2, 4, 4)) == Approx(4.0 / 100.0));
  REQUIRE(box_iou(a, Box(5, 5, 4, 4)) == 0.0);
  REQUIRE(box_iou(a, Box(std::numeric_limits<double>::quiet_NaN(), 0, 1, 1)) == 0.0);
}

TEST_CASE("untruncated box Jacobians match central differences", "[geometry][jacobian]") {
  const Intrinsics K = ref_K();
  Rng rng(11);
  int n = 0;
  for (int i = 0; i < 200; ++i) {
    Pose T;
    Quadric q;
    const double z_ = rng.uni(2.5, 9.0), v_ = rng.uni(-200, 680), u_ = rng.uni(-200, 840);  // x86-64's order
    random_scene(rng, K, u_, v_, z_, &T, &q);
    Box b;
    if (predict_box_untruncated(T, q, K, &b) != Status::kOk) continue;
    ++n;
    const double err = jacobian_error(T, q, K, false);
    INFO("case " << i << " err " << err);
    REQUIRE(err < 1e-6);
  }
  REQUIRE(n > 150);
}

TEST_CASE("truncated box Jacobians match central differences", "[geometry][jacobian][truncation]") {
  const Intrinsics K = ref_K();
  Rng rng(12);
  int inside = 0, truncated = 0, two_sides = 0;
  for (int i = 0; i < 600; ++i) {
    Pose T;
    Quadric q;
    const double z_ = rng.uni(1.5, 6.0), v_ = rng.uni(-150, 630), u_ = rng.uni(-150, 790);  // x86-64's order
    random_scene(rng, K, u_, v_, z_, &T, &q);
    Box b, full;
    if (predict_box(T, q, K, &b) != Status::kOk) continue;
    REQUIRE(predict_box_untruncated(T, q, K, &full) == Status::kOk);
    // Stay away from configurations where the active candidate switches
    // (ellipse tangent to a border): the box is not differentiable there.
    const double gap = 1e-3;
    bool near_switch = false;
    for (int k = 0; k < 4; ++k) {
      const double lim = (k == 0 || k == 1) ? 0.0 : (k == 2 ? K.width : K.height);
      if (std::fabs(full(k) - lim) < gap) near_switch = true;
    }
    if (near_switch) continue;
    const int cut = int(full(0) < 0) + int(full(1) < 0) + int(full(2) > K.width) + int(full(3) > K.height);
    if (cut == 0) ++inside;
    if (cut >= 1) ++truncated;
    if (cut >= 2) ++two_sides;
    const double err = jacobian_error(T, q, K, true);
    INFO("case " << i << " cut " << cut << " err " << err);
    REQUIRE(err < 1e-6);
  }
  REQUIRE(inside > 20);
  REQUIRE(truncated > 50);
  REQUIRE(two_sides > 20);
}

TEST_CASE("random scenes: a status or a finite box, never NaN", "[geometry][degenerate]") {
  const Intrinsics K = ref_K();
  Rng rng(13);
  int ok = 0, errs = 0;
  for (int i = 0; i < 3000; ++i) {
    Pose T;
    T.R = rng.rot();
    T.t = rng.vec(-5, 5);
    Quadric q;
    q.R = rng.rot();
    q.t = rng.vec(-5, 5);
    const double e2 = rng.uni(-10, 8), e1 = rng.uni(-10, 8), e0 = rng.uni(-10, 8);  // x86-64's order
    q.s = Vec3(std::exp(e0), std::exp(e1), std::exp(e2));
    Box b = Box::Zero();
    Eigen::Matrix<double, 4, 6> Jx = Eigen::Matrix<double, 4, 6>::Zero();
    Eigen::Matrix<double, 4, 9> Jq = Eigen::Matrix<double, 4, 9>::Zero();
    const Status st = predict_box(T, q, K, &b, &Jx, &Jq);
    REQUIRE(b.allFinite());
    REQUIRE(Jx.allFinite());
    REQUIRE(Jq.allFinite());
    if (st == Status::kOk) {
      ++ok;
      REQUIRE(box_valid(b));
      REQUIRE(b(0) >= 0.0);
      REQUIRE(b(1) >= 0.0);
      REQUIRE(b(2) <= K.width);
      REQUIRE(b(3) <= K.height);
    } else {
      ++errs;
    }
  }
  REQUIRE(ok > 50);
  REQUIRE(errs > 100);
}
