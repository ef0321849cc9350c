// Factors: analytic Jacobians vs central differences, robust kernels, prior
// targets, invalid inputs.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <new>

#include "objslam/core/factors/factors.hpp"
#include "objslam/core/geometry/iou3d.hpp"
#include "core_test_util.hpp"

// Counting global operator new: the per-frame calls must not allocate.
static long g_news = 0;
void* operator new(std::size_t n) {
  ++g_news;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

using namespace objslam;
using objslam::test::numeric_jacobian;
using objslam::test::rel_err;
using objslam::test::Rng;

namespace {

using objslam::test::retract_pose;
using objslam::test::retract_quadric;

Pose random_pose(Rng& rng, double trans = 3.0) {
  Pose T;
  T.R = rng.rot();
  T.t = rng.vec(-trans, trans);
  return T;
}

Quadric random_quadric(Rng& rng) {
  Quadric q;
  q.R = rng.rot();
  q.t = rng.vec(-3, 3);
  q.s = rng.vec(0.2, 2.0);
  return q;
}

using objslam::test::ref_K;

Mat6 random_sqrt_info(Rng& rng) {
  Mat6 W = Mat6::Zero();
  for (int i = 0; i < 6; ++i) {
    W(i, i) = rng.uni(5, 50);
    for (int j = i + 1; j < 6; ++j) W(i, j) = rng.uni(-2, 2);
  }
  return W;
}

constexpr double kTol = 1e-6;  // relative, see rel_err

}  // namespace

TEST_CASE("odometry residual and Jacobians", "[factors][odometry][jacobian]") {
  Rng rng(31);
  for (int i = 0; i < 200; ++i) {
    const Pose Ti = random_pose(rng);
    // Near and far from the measurement (rotation errors up to ~2.5 rad).
    const Pose u = se3::retract(Pose{}, (Vec6() << rng.vec(-1, 1), rng.vec(-0.5, 0.5)).finished());
    const double spread = (i % 2) ? 0.05 : 1.4;
    const Pose Tj = se3::retract(Ti * u, (Vec6() << rng.vec(-spread, spread), rng.vec(-spread, spread)).finished());
    const Mat6 W = random_sqrt_info(rng);
    OdometryEval e;
    REQUIRE(eval_odometry(Ti, Tj, u, W, &e) == Status::kOk);
    REQUIRE((e.r - W * se3::local(Ti * u, Tj)).cwiseAbs().maxCoeff() < 1e-12);
    REQUIRE(e.cost == Approx(0.5 * e.r.squaredNorm()));
    auto r_of = [&](const Pose& a, const Pose& b) {
      OdometryEval o;
      REQUIRE(eval_odometry(a, b, u, W, &o) == Status::kOk);
      return Vec6(o.r);
    };
    const auto Ni = numeric_jacobian<6, 6>(Ti, [&](const Pose& p) { return r_of(p, Tj); }, retract_pose);
    const auto Nj = numeric_jacobian<6, 6>(Tj, [&](const Pose& p) { return r_of(Ti, p); }, retract_pose);
    INFO("case " << i);
    REQUIRE(rel_err(e.J_i, Ni) < kTol);
    REQUIRE(rel_err(e.J_j, Nj) < kTol);
  }
  // Exact measurement: zero residual.
  const Pose Ti = random_pose(rng), u = random_pose(rng, 1.0);
  OdometryEval e;
  REQUIRE(eval_odometry(Ti, Ti * u, u, Mat6::Identity(), &e) == Status::kOk);
  REQUIRE(e.r.cwiseAbs().maxCoeff() < 1e-12);
  // Invalid input.
  Pose bad = Ti;
  bad.t(1) = std::numeric_limits<double>::quiet_NaN();
  e.cost = 5;
  REQUIRE(eval_odometry(bad, Ti, u, Mat6::Identity(), &e) == Status::kInvalidInput);
  REQUIRE(e.cost == 5);
  FactorParams p;
  const Mat6 W = odometry_sqrt_info(p);
  REQUIRE(W(0, 0) == Approx(1.0 / p.odom_sigma_trans));
  REQUIRE(W(5, 5) == Approx(1.0 / p.odom_sigma_rot));
}

TEST_CASE("robust kernels: cost, weight and IRLS scaling", "[factors][robust]") {
  for (const RobustKernel k : {RobustKernel::kNone, RobustKernel::kHuber, RobustKernel::kCauchy}) {
    for (const double e : {0.0, 0.3, 1.9, 2.0, 2.1, 5.0, 40.0}) {
      const double e2 = e * e;
      const RobustValue v = robust_value(k, 2.0, e2);
      // w = d rho / d e2 = d(2 cost)/d e2, by central differences.
      const double h = 1e-6 * (1.0 + e2);
      const double w_num =
          (robust_value(k, 2.0, e2 + h).cost - robust_value(k, 2.0, std::fmax(0.0, e2 - h)).cost) * 2.0 /
          (e2 + h - std::fmax(0.0, e2 - h));
      INFO(int(k) << " e=" << e);
      REQUIRE(v.sqrt_w * v.sqrt_w == Approx(w_num).epsilon(1e-5));
      REQUIRE(v.cost <= 0.5 * e2 + 1e-15);
      if (e <= 2.0 && k != RobustKernel::kCauchy) REQUIRE(v.cost == Approx(0.5 * e2));
    }
  }
  REQUIRE(robust_value(RobustKernel::kHuber, 2.0, std::numeric_limits<double>::quiet_NaN()).sqrt_w == 0.0);
}

TEST_CASE("box factor Jacobians, robust scaling and mask", "[factors][box][jacobian]") {
  const Intrinsics K = ref_K();
  Rng rng(32);
  int n = 0, robust_active = 0;
  for (int i = 0; i < 300; ++i) {
    Pose T = random_pose(rng);
    const double z = rng.uni(1.5, 7.0);
    Quadric q;
    q.R = rng.rot();
    const double fy = rng.uni(-0.6, 0.6), fx = rng.uni(-0.8, 0.8);  // one draw per statement, x86-64's order
    q.t = T * Vec3(fx * z, fy * z, z);
    q.s = rng.vec(0.2, 1.0);
    Box pred, full;
    if (predict_box(T, q, K, &pred) != Status::kOk) continue;
    REQUIRE(predict_box_untruncated(T, q, K, &full) == Status::kOk);
    bool near_switch = false;
    for (int k = 0; k < 4; ++k) {
      const double lim = k < 2 ? 0.0 : (k == 2 ? K.width : K.height);
      if (std::fabs(full(k) - lim) < 1e-3) near_switch = true;
    }
    if (near_switch) continue;
    ++n;
    // One draw per statement, in x86-64's order (rng.vec draws z, y, x).
    const double m3 = rng.uni(-15, 15), m2 = rng.uni(-15, 15), m1 = rng.uni(-15, 15);
    const double m0 = rng.vec(-15, 15).x();
    const Box measured = pred + Vec4(m0, m1, m2, m3);
    FactorParams p;
    p.box_kernel = (i % 3 == 0) ? RobustKernel::kNone : (i % 3 == 1 ? RobustKernel::kHuber : RobustKernel::kCauchy);
    BoxMask mask;
    mask.use[static_cast<std::size_t>(i % 4)] = (i % 5 != 0);
    BoxEval e;
    REQUIRE(eval_box(T, q, K, measured, mask, p, &e) == Status::kOk);
    // Whitened (pre-kernel) residual as a function of the variables.
    auto rw = [&](const Pose& Tp, const Quadric& qp) {
      Box b;
      REQUIRE(predict_box(Tp, qp, K, &b) == Status::kOk);
      Vec4 r = (measured - b).cwiseQuotient(box_side_sigma(measured, p));
      for (int k = 0; k < 4; ++k) {
        if (!mask.use[static_cast<std::size_t>(k)]) r(k) = 0.0;
      }
      return r;
    };
    const Vec4 r0 = rw(T, q);
    const RobustValue rv = robust_value(p.box_kernel, p.box_kernel_width, r0.squaredNorm());
    if (rv.sqrt_w < 1.0) ++robust_active;
    REQUIRE((e.r - rv.sqrt_w * r0).cwiseAbs().maxCoeff() < 1e-9);
    REQUIRE(e.cost == Approx(rv.cost));
    const auto Nx = numeric_jacobian<4, 6>(T, [&](const Pose& Tp) { return rw(Tp, q); }, retract_pose);
    const auto Nq = numeric_jacobian<4, 9>(q, [&](const Quadric& qp) { return rw(T, qp); }, retract_quadric);
    INFO("case " << i);
    REQUIRE(rel_err(e.J_x, rv.sqrt_w * Nx) < kTol);
    REQUIRE(rel_err(e.J_q, rv.sqrt_w * Nq) < kTol);
    for (int k = 0; k < 4; ++k) {
      if (mask.use[static_cast<std::size_t>(k)]) continue;
      REQUIRE(e.r(k) == 0.0);
      REQUIRE(e.J_x.row(k).isZero());
      REQUIRE(e.J_q.row(k).isZero());
    }
  }
  REQUIRE(n > 150);
  REQUIRE(robust_active > 30);
}

TEST_CASE("eval_box_validated gives eval_box's result, bit for bit", "[factors][box]") {
  // The solver checks each pose and quadric once per linearisation and then
  // evaluates their boxes without the per-box input tests; everything else
  // must be the same: status, cost, chi2, residual and Jacobians.
  const Intrinsics K = ref_K();
  Rng rng(91);
  int ok = 0, failed = 0;
  for (int i = 0; i < 400; ++i) {
    const Pose T = random_pose(rng);
    Quadric q = random_quadric(rng);
    if (i % 3 == 0) q.t = T * Vec3(rng.uni(-1, 1), rng.uni(-1, 1), rng.uni(1.5, 6.0));  // mostly in view
    if (i % 7 == 0) q.shape = QuadricShape::kBox;
    if (!q.valid()) continue;
    const Box measured(rng.uni(0, 300), rng.uni(0, 200), rng.uni(320, 640), rng.uni(240, 480));
    FactorParams p;
    p.box_kernel = i % 2 ? RobustKernel::kHuber : RobustKernel::kNone;
    BoxMask mask;
    mask.use[static_cast<std::size_t>(i % 4)] = (i % 5 != 0);
    BoxEval a, b;
    a.cost = b.cost = -1;
    const double w = i % 4 == 0 ? 0.5 : 1.0;
    const Status sa = eval_box(T, q, K, measured, mask, p, &a, w);
    const Status sb = eval_box_validated(T, q, K, measured, mask, p, &b, w);
    INFO("case " << i);
    REQUIRE(sa == sb);
    REQUIRE(std::memcmp(&a.cost, &b.cost, sizeof(double)) == 0);
    if (sa != Status::kOk) {
      ++failed;
      continue;
    }
    ++ok;
    REQUIRE(std::memcmp(&a.chi2, &b.chi2, sizeof(double)) == 0);
    REQUIRE(std::memcmp(a.r.data(), b.r.data(), sizeof(double) * 4) == 0);
    REQUIRE(std::memcmp(a.J_x.data(), b.J_x.data(), sizeof(double) * 24) == 0);
    REQUIRE(std::memcmp(a.J_q.data(), b.J_q.data(), sizeof(double) * 36) == 0);
  }
  REQUIRE(ok > 50);
  REQUIRE(failed > 20);  // behind the camera, camera inside, outside the image
}

TEST_CASE("box factor reports projection failures without writing", "[factors][box][degenerate]") {
  const Intrinsics K = ref_K();
  Quadric q;
  q.t = Vec3(0, 0, 20);
  q.s = Vec3(1, 2, 3);
  Pose T;
  T.t = Vec3(0, 0, 30);
  BoxEval e;
  e.cost = 77;
  REQUIRE(eval_box(T, q, K, Box(1, 1, 50, 50), BoxMask{}, FactorParams{}, &e) == Status::kBehindCamera);
  REQUIRE(e.cost == 77);
  T.t = Vec3(0, 0, 19);
  REQUIRE(eval_box(T, q, K, Box(1, 1, 50, 50), BoxMask{}, FactorParams{}, &e) == Status::kCameraInside);
  FactorParams p;
  p.sigma_px = 0;
  T.t = Vec3(0, 0, 0);
  REQUIRE(eval_box(T, q, K, Box(1, 1, 50, 50), BoxMask{}, p, &e) == Status::kInvalidInput);
  REQUIRE(e.cost == 77);
}

TEST_CASE("size prior: target, permutation and Jacobian", "[factors][size][jacobian]") {
  Rng rng(33);
  const Vec3 sa = prior_semi_axes(1.8, 0.6, 0.9);
  REQUIRE(sa(0) == Approx(0.3));
  REQUIRE(sa(1) == Approx(0.45));
  REQUIRE(sa(2) == Approx(0.9));
  const Vec3 so(0.7, 0.2, 0.5);
  const SizePriorTarget t = size_prior_target(sa, so, 0.8, 1.5);
  REQUIRE((t.s_hat - (0.8 * sa + 0.2 * sorted3(so))).cwiseAbs().maxCoeff() < 1e-15);
  REQUIRE((t.sigma - 1.5 * sa).cwiseAbs().maxCoeff() < 1e-15);
  REQUIRE((size_prior_target(sa, so, 7.0, 1.0).s_hat - sa).cwiseAbs().maxCoeff() < 1e-15);  // p clamped
  for (int i = 0; i < 100; ++i) {
    const Quadric q = random_quadric(rng);
    const Vec3 s_hat = sorted3(rng.vec(0.1, 2.0));
    const Vec3 sigma = rng.vec(0.1, 1.0);
    Prior3Eval e;
    REQUIRE(eval_size_prior(q, s_hat, sigma, &e) == Status::kOk);
    Vec3 expect;
    for (int k = 0; k < 3; ++k) expect(k) = std::log(sorted3(q.s)(k) / s_hat(k)) / std::log1p(sigma(k) / s_hat(k));
    REQUIRE((e.r - expect).cwiseAbs().maxCoeff() < 1e-12);
    const auto N = numeric_jacobian<3, 9>(q, [&](const Quadric& qp) {
      Prior3Eval o;
      REQUIRE(eval_size_prior(qp, s_hat, sigma, &o) == Status::kOk);
      return Vec3(o.r);
    }, retract_quadric);
    REQUIRE(rel_err(e.J_q, N) < kTol);
    REQUIRE(e.cost == Approx(0.5 * e.r.squaredNorm()));
  }
  // Ties resolve by index; permutation is ascending.
  const auto perm = sort_permutation(Vec3(2, 1, 2));
  REQUIRE(perm[0] == 1);
  REQUIRE(perm[1] == 0);
  REQUIRE(perm[2] == 2);
  Prior3Eval e;
  REQUIRE(eval_size_prior(Quadric{}, Vec3::Ones(), Vec3(1, 0, 1), &e) == Status::kInvalidInput);
  // Near the target the log form is the paper's linear residual to first order;
  // a collapsing axis costs without bound (the linear form stopped at 2).
  Quadric q;
  q.s = Vec3(0.101, 0.2, 0.3);
  REQUIRE(eval_size_prior(q, Vec3(0.1, 0.2, 0.3), Vec3(0.05, 0.1, 0.15), &e) == Status::kOk);
  REQUIRE(e.r(0) == Approx(0.001 / 0.05).epsilon(0.25));
  double last = 0;
  for (double f : {0.5, 0.25, 0.1, 0.01, 0.001}) {
    q.s = Vec3(0.1 * f, 0.2, 0.3);
    REQUIRE(eval_size_prior(q, Vec3(0.1, 0.2, 0.3), Vec3(0.05, 0.1, 0.15), &e) == Status::kOk);
    REQUIRE(e.cost > last);
    last = e.cost;
  }
  REQUIRE(last > 50.0 * 2.0);
  q.s = Vec3(0.0, 0.2, 0.3);
  REQUIRE(eval_size_prior(q, Vec3(0.1, 0.2, 0.3), Vec3(0.05, 0.1, 0.15), &e) == Status::kInvalidInput);
}

TEST_CASE("centroid prior: residual and Jacobian", "[factors][centroid][jacobian]") {
  Rng rng(34);
  for (int i = 0; i < 50; ++i) {
    const Quadric q = random_quadric(rng);
    const Vec3 ta = rng.vec(-3, 3);
    const Vec3 sigma = centroid_prior_sigma(rng.vec(0.1, 1.0), 1.2);
    Prior3Eval e;
    REQUIRE(eval_centroid_prior(q, ta, sigma, &e) == Status::kOk);
    REQUIRE((e.r - (q.t - ta).cwiseQuotient(sigma)).cwiseAbs().maxCoeff() < 1e-12);
    const auto N = numeric_jacobian<3, 9>(q, [&](const Quadric& qp) {
      Prior3Eval o;
      REQUIRE(eval_centroid_prior(qp, ta, sigma, &o) == Status::kOk);
      return Vec3(o.r);
    }, retract_quadric);
    REQUIRE(rel_err(e.J_q, N) < kTol);
  }
  Prior3Eval e;
  REQUIRE(eval_centroid_prior(Quadric{}, Vec3(std::numeric_limits<double>::infinity(), 0, 0), Vec3::Ones(), &e) ==
          Status::kInvalidInput);
}

TEST_CASE("depth centroid observation: residual, Jacobians, kernel and weight", "[factors][centroid][jacobian]") {
  Rng rng(36);
  FactorParams fp;
  fp.box_kernel = RobustKernel::kNone;
  for (int i = 0; i < 50; ++i) {
    const Pose T = random_pose(rng);
    const Quadric q = random_quadric(rng);
    const Vec3 m = T.inverse() * q.t + rng.vec(-0.3, 0.3);
    const double sigma = rng.uni(0.02, 0.3);
    CentroidObsEval e;
    REQUIRE(eval_centroid_obs(T, q, m, sigma, fp, &e) == Status::kOk);
    REQUIRE((e.r - (T.R.transpose() * (q.t - T.t) - m) / sigma).cwiseAbs().maxCoeff() < 1e-12);
    REQUIRE(e.cost == Approx(0.5 * e.r.squaredNorm()));
    const auto Nx = numeric_jacobian<3, 6>(T, [&](const Pose& Tp) {
      CentroidObsEval o;
      REQUIRE(eval_centroid_obs(Tp, q, m, sigma, fp, &o) == Status::kOk);
      return Vec3(o.r);
    }, retract_pose);
    const auto Nq = numeric_jacobian<3, 9>(q, [&](const Quadric& qp) {
      CentroidObsEval o;
      REQUIRE(eval_centroid_obs(T, qp, m, sigma, fp, &o) == Status::kOk);
      return Vec3(o.r);
    }, retract_quadric);
    REQUIRE(rel_err(e.J_x, Nx) < kTol);
    REQUIRE(rel_err(e.J_q, Nq) < kTol);
    // A weight w scales the information (r, J by sqrt(w)) and the cost, not chi^2.
    CentroidObsEval w;
    REQUIRE(eval_centroid_obs(T, q, m, sigma, fp, &w, 0.25) == Status::kOk);
    REQUIRE(w.chi2 == Approx(e.chi2));
    REQUIRE((w.r - 0.5 * e.r).norm() < 1e-12);
    REQUIRE(w.cost == Approx(0.25 * e.cost));
  }
  // Huber: beyond the width the cost grows linearly in |r|.
  FactorParams hub;
  const Pose T;
  Quadric q;
  q.t = Vec3(0, 0, 5);
  CentroidObsEval h;
  REQUIRE(eval_centroid_obs(T, q, Vec3(1.0, 0, 5), 0.1, hub, &h) == Status::kOk);  // |r| = 10
  const double k = hub.box_kernel_width;
  REQUIRE(h.chi2 == Approx(100.0));
  REQUIRE(h.cost == Approx(0.5 * (2 * k * 10.0 - k * k)));
  // sigma from the box: k_c times the half diagonal at depth z.
  Intrinsics K;
  K.fx = 500, K.fy = 500, K.cx = 320, K.cy = 240, K.width = 640, K.height = 480;
  REQUIRE(centroid_obs_sigma(Box(100, 100, 400, 500), 2.0, K, 0.5) == Approx(0.5 * 0.5 * 2.0 * std::hypot(0.6, 0.8)));
  CentroidObsEval bad;
  REQUIRE(eval_centroid_obs(T, q, Vec3(NAN, 0, 0), 0.1, hub, &bad) == Status::kInvalidInput);
  REQUIRE(eval_centroid_obs(T, q, Vec3::Zero(), 0.0, hub, &bad) == Status::kInvalidInput);
}

namespace {
// A quadric 2.5-6 m in front of a random camera (the camera outside it) and the
// ray from the camera through q.t + R (s o v): v = 0 through the centre, |v| -> 1
// towards the outline and beyond.
struct DepthCase {
  Pose T;
  Quadric q;
  Vec3 ray;
};
DepthCase depth_case(Rng& rng, const Vec3& v, QuadricShape shape) {
  DepthCase c;
  c.T = random_pose(rng);
  c.q.R = rng.rot();
  c.q.s = rng.vec(0.1, 0.6);
  c.q.t = c.T * Vec3(rng.uni(-1, 1), rng.uni(-1, 1), rng.uni(2.5, 6.0));
  c.q.shape = shape;
  const Vec3 pc = c.T.inverse() * (c.q.t + c.q.R * c.q.s.cwiseProduct(v));
  c.ray = pc / pc.z();
  return c;
}
Vec3 in_quadric_frame(const DepthCase& c, double lambda) {
  return c.q.R.transpose() * (c.T * (lambda * c.ray) - c.q.t);
}
}  // namespace

TEST_CASE("surface depth observation: first surface, Jacobians, rim and miss", "[factors][depth][jacobian]") {
  Rng rng(37);
  FactorParams fp;
  fp.box_kernel = RobustKernel::kNone;
  // |v| up to 1.6: inside the rim, in its tangent continuation, beyond (closest approach).
  const double radii[] = {0.0, 0.3, 0.6, 0.8, 0.95, 1.05, 1.2, 1.6};
  for (QuadricShape shape : {QuadricShape::kEllipsoid, QuadricShape::kBox}) {
    for (int i = 0; i < 160; ++i) {
      const double rad = radii[i % 8];
      Vec3 v = rng.vec(-1, 1);
      v = shape == QuadricShape::kBox ? Vec3(rad * v / v.cwiseAbs().maxCoeff()) : Vec3(rad * v.normalized());
      const DepthCase c = depth_case(rng, v, shape);
      DepthMeasurement m;
      m.ray = c.ray;
      m.z = (c.T.inverse() * c.q.t).z() + rng.uni(-0.5, 0.2);
      m.sigma = rng.uni(0.01, 0.2);
      DepthObsEval e;
      REQUIRE(eval_depth_obs(c.T, c.q, m, fp, &e) == Status::kOk);
      INFO("shape " << static_cast<int>(shape) << " case " << i << " |v| " << rad << " depth " << e.depth);
      REQUIRE(e.r == Approx((e.depth - m.z) / m.sigma).margin(1e-12));
      REQUIRE(e.cost == Approx(0.5 * e.r * e.r));
      // Where the ray meets the landmark well inside its outline, λ d is its
      // first surface: on it, and just before it outside.
      const bool hit = shape == QuadricShape::kBox ? rad < 0.99 : rad < 0.85;
      if (hit) {
        const auto level = [&](double lambda) {
          const Vec3 u = in_quadric_frame(c, lambda).cwiseQuotient(c.q.s);
          return shape == QuadricShape::kBox ? u.cwiseAbs().maxCoeff() : u.norm();
        };
        REQUIRE(level(e.depth) == Approx(1.0).margin(1e-9));
        REQUIRE(level(e.depth * (1 - 1e-4)) > 1.0);
        REQUIRE(level(e.depth * (1 + 1e-4)) < 1.0);
      }
      const auto Nx = numeric_jacobian<1, 6>(c.T, [&](const Pose& Tp) {
        DepthObsEval o;
        REQUIRE(eval_depth_obs(Tp, c.q, m, fp, &o) == Status::kOk);
        return Eigen::Matrix<double, 1, 1>(o.r);
      }, retract_pose);
      const auto Nq = numeric_jacobian<1, 9>(c.q, [&](const Quadric& qp) {
        DepthObsEval o;
        REQUIRE(eval_depth_obs(c.T, qp, m, fp, &o) == Status::kOk);
        return Eigen::Matrix<double, 1, 1>(o.r);
      }, retract_quadric);
      REQUIRE(rel_err(e.J_x, Nx) < kTol);
      REQUIRE(rel_err(e.J_q, Nq) < kTol);
      // A weight w scales the information (r, J by sqrt(w)) and the cost, not chi^2.
      DepthObsEval w;
      REQUIRE(eval_depth_obs(c.T, c.q, m, fp, &w, 0.25) == Status::kOk);
      REQUIRE(w.chi2 == Approx(e.chi2));
      REQUIRE(std::fabs(w.r - 0.5 * e.r) < 1e-12);
      REQUIRE(w.cost == Approx(0.25 * e.cost));
    }
  }
  // Continuous from the centre across the rim to a miss: a sweep of the ray
  // over an ellipsoid and a box moves the prediction in small steps only.
  for (QuadricShape shape : {QuadricShape::kEllipsoid, QuadricShape::kBox}) {
    Rng r2(38);
    const Vec3 dir = r2.vec(-1, 1).normalized();
    const Pose T;
    Quadric q;
    q.t = Vec3(0.1, -0.2, 3.0);
    q.R = so3::Exp(Vec3(0.3, -0.5, 0.2));
    q.s = Vec3(0.4, 0.25, 0.3);
    q.shape = shape;
    double prev = 0, max_step = 0;
    for (int k = 0; k <= 4000; ++k) {
      const Vec3 p = q.t + q.R * q.s.cwiseProduct(1.6 * k / 4000.0 * dir);
      double lambda = 0;
      REQUIRE(predict_surface_depth(T, q, p / p.z(), &lambda, nullptr, nullptr) == Status::kOk);
      if (k > 0) max_step = std::fmax(max_step, std::fabs(lambda - prev));
      prev = lambda;
    }
    INFO("shape " << static_cast<int>(shape));
    REQUIRE(max_step < 2e-3);  // 4000 steps over ~1 m of silhouette: a jump would be ~0.1 m
  }
  // Huber: beyond the width the cost grows linearly in |r|.
  FactorParams hub;
  Quadric q;
  q.t = Vec3(0, 0, 5);
  q.s = Vec3(1, 1, 1);
  DepthObsEval h;
  DepthMeasurement m;
  m.z = 3.0;  // the sphere's front at 4 m: r = 10 at sigma 0.1
  m.sigma = 0.1;
  REQUIRE(eval_depth_obs(Pose{}, q, m, hub, &h) == Status::kOk);
  REQUIRE(h.depth == Approx(4.0));
  const double k = hub.box_kernel_width;
  REQUIRE(h.chi2 == Approx(100.0));
  REQUIRE(h.cost == Approx(0.5 * (2 * k * 10.0 - k * k)));
  q.shape = QuadricShape::kBox;
  REQUIRE(eval_depth_obs(Pose{}, q, m, hub, &h) == Status::kOk);
  REQUIRE(h.depth == Approx(4.0));
  // Sigma: the sensor's z^2 term and k_d times the box's half diagonal at z.
  Intrinsics K;
  K.fx = 500, K.fy = 500, K.cx = 320, K.cy = 240, K.width = 640, K.height = 480;
  const double shape_sigma = 0.1 * 0.5 * 2.0 * std::hypot(0.6, 0.8), sensor = 0.0025 * 4.0;
  REQUIRE(depth_obs_sigma(Box(100, 100, 400, 500), 2.0, K, 0.1, 0.0025) == Approx(std::hypot(shape_sigma, sensor)));
  // Invalid input; the camera inside (the near root behind it); a landmark behind.
  DepthObsEval bad;
  m.sigma = 0;
  REQUIRE(eval_depth_obs(Pose{}, q, m, hub, &bad) == Status::kInvalidInput);
  m.sigma = 0.1;
  m.z = NAN;
  REQUIRE(eval_depth_obs(Pose{}, q, m, hub, &bad) == Status::kInvalidInput);
  m.z = 3.0;
  for (QuadricShape shape : {QuadricShape::kEllipsoid, QuadricShape::kBox}) {
    Quadric inside;
    inside.shape = shape;
    inside.s = Vec3(2, 2, 2);
    REQUIRE(eval_depth_obs(Pose{}, inside, m, hub, &bad) == Status::kBehindCamera);
    Quadric behind = q;
    behind.shape = shape;
    behind.t = Vec3(0, 0, -5);
    REQUIRE(eval_depth_obs(Pose{}, behind, m, hub, &bad) == Status::kBehindCamera);
  }
}

TEST_CASE("orientation prior: residual, symmetry and Jacobian", "[factors][orientation][jacobian]") {
  Rng rng(35);
  for (int i = 0; i < 200; ++i) {
    Quadric q = random_quadric(rng);
    const Mat3 Ra = (i % 2) ? Mat3(q.R * so3::Exp(rng.vec(-0.4, 0.4))) : rng.rot();
    const Vec3 sigma = rng.vec(0.05, 2.5);
    Prior3Eval e;
    REQUIRE(eval_orientation_prior(q, Ra, sigma, &e) == Status::kOk);
    // |r| is the smallest over the four sign-flipped prior frames.
    double best = 1e9;
    for (const Vec3& f : {Vec3(1, 1, 1), Vec3(1, -1, -1), Vec3(-1, 1, -1), Vec3(-1, -1, 1)}) {
      best = std::fmin(best, so3::Log((Ra * f.asDiagonal()).transpose() * q.R).norm());
    }
    REQUIRE(e.r.cwiseProduct(sigma).norm() == Approx(best).margin(1e-12));
    REQUIRE(best <= M_PI / 2.0 * std::sqrt(3.0) + 1e-9);
    // Flipping two axes of the prior frame changes nothing.
    Prior3Eval f;
    REQUIRE(eval_orientation_prior(q, Ra * Vec3(-1, -1, 1).asDiagonal(), sigma, &f) == Status::kOk);
    REQUIRE(f.r.norm() == Approx(e.r.norm()).margin(1e-9));
    // Jacobian (stay off the branch switches: unique best flip).
    const auto N = numeric_jacobian<3, 9>(q, [&](const Quadric& qp) {
      Prior3Eval o;
      REQUIRE(eval_orientation_prior(qp, Ra, sigma, &o) == Status::kOk);
      return Vec3(o.r);
    }, retract_quadric, 1e-7);
    INFO("case " << i);
    REQUIRE(rel_err(e.J_q, N) < 1e-5);
  }
  // Yaw about the prior's z (= world up) lands in the third component.
  const Mat3 Ra = rng.rot();
  Quadric q;
  q.R = Ra * so3::Exp(Vec3(0, 0, 0.7));
  Prior3Eval e;
  REQUIRE(eval_orientation_prior(q, Ra, Vec3(0.1, 0.1, 2.0), &e) == Status::kOk);
  REQUIRE((e.r - Vec3(0, 0, 0.7 / 2.0)).cwiseAbs().maxCoeff() < 1e-12);
  q.R(0, 0) = 3;
  REQUIRE(eval_orientation_prior(q, Ra, Vec3::Ones(), &e) == Status::kInvalidInput);
}

TEST_CASE("orientation prior targets are gravity aligned and consistent", "[factors][orientation]") {
  Rng rng(36);
  FactorParams p;
  for (int i = 0; i < 300; ++i) {
    const std::uint8_t code = static_cast<std::uint8_t>(i % 3);
    const Vec3 up = (i % 4 == 0) ? Vec3(0, 0, 1) : rng.vec(-1, 1).normalized();
    Quadric q0 = random_quadric(rng);
    if (i % 2 == 0) {
      // Nearly gravity aligned initial estimate (the usual case).
      Mat3 B;
      B.col(2) = up;
      B.col(0) = (Vec3::UnitX() - up.x() * up).normalized();
      if (!B.col(0).allFinite() || B.col(0).norm() < 0.5) B.col(0) = (Vec3::UnitY() - up.y() * up).normalized();
      B.col(1) = up.cross(Vec3(B.col(0)));
      q0.R = B * so3::Exp(Vec3(0, 0, rng.uni(-3, 3))) * so3::Exp(rng.vec(-0.15, 0.15));
      // random axis permutation, as an initialiser might produce
      const int r = i % 3;
      Mat3 P = Mat3::Zero();
      for (int k = 0; k < 3; ++k) P((k + r) % 3, k) = 1.0;
      q0.R = q0.R * P;
    }
    OrientationTarget t;
    INFO("case " << i << " code " << int(code));
    REQUIRE(orientation_prior_target(code, q0, up, p, &t) == Status::kOk);
    // R_alpha: rotation, third column = up.
    REQUIRE(is_rotation(t.R_alpha));
    REQUIRE((t.R_alpha.col(2) - up).norm() < 1e-12);
    REQUIRE((t.sigma - Vec3(p.k_x, p.k_y, p.k_z)).norm() == 0.0);
    // R_init and s describe the same ellipsoid as the initial quadric.
    REQUIRE(is_rotation(t.R_init));
    Quadric q1 = q0;
    q1.R = t.R_init;
    q1.s = t.s;
    REQUIRE((q1.dual() - q0.dual()).cwiseAbs().maxCoeff() < 1e-9);
    REQUIRE(sorted3(t.s) == sorted3(q0.s));
    // Each R_init column is aligned (non-negative dot) with R_alpha's for x, y.
    REQUIRE(t.R_init.col(0).dot(t.R_alpha.col(0)) >= 0.0);
    REQUIRE(t.R_init.col(1).dot(t.R_alpha.col(1)) >= 0.0);
    const Vec3 vert(std::fabs(q0.R.col(0).dot(up)), std::fabs(q0.R.col(1).dot(up)), std::fabs(q0.R.col(2).dot(up)));
    if (code == 0) {
      REQUIRE(t.s(2) == q0.s.maxCoeff());
    } else if (code == 1) {
      REQUIRE(t.s(0) == q0.s.maxCoeff());
      // x = the longest axis projected on the horizontal plane
      int il = 0;
      for (int k = 1; k < 3; ++k) {
        if (q0.s(k) > q0.s(il)) il = k;
      }
      const Vec3 h = q0.R.col(il) - q0.R.col(il).dot(up) * up;
      if (h.norm() > 1e-6) REQUIRE(std::fabs(h.normalized().dot(t.R_alpha.col(0))) == Approx(1.0));
    } else {
      int ih = 0;
      for (int k = 1; k < 3; ++k) {
        if (vert(k) < vert(ih)) ih = k;
      }
      REQUIRE(t.s(1) == q0.s(ih));
      const Vec3 h = q0.R.col(ih) - q0.R.col(ih).dot(up) * up;
      REQUIRE((h.normalized() - t.R_alpha.col(1)).norm() < 1e-9);
      REQUIRE((t.R_alpha.col(0) - t.R_alpha.col(1).cross(up)).norm() < 1e-12);
    }
    if (i % 2 == 0 && code == 2) {
      // Gravity-aligned initial quadric: the prior residual at R_init is small in tilt.
      Prior3Eval e;
      q1.R = t.R_init;
      REQUIRE(eval_orientation_prior(q1, t.R_alpha, t.sigma, &e) == Status::kOk);
      const Vec3 raw = e.r.cwiseProduct(t.sigma);
      REQUIRE(raw.head<2>().norm() < 0.3);
    }
  }
  OrientationTarget t;
  REQUIRE(orientation_prior_target(3, Quadric{}, Vec3(0, 0, 1), p, &t) == Status::kInvalidInput);
  REQUIRE(orientation_prior_target(0, Quadric{}, Vec3::Zero(), p, &t) == Status::kInvalidInput);
  // An initial quadric with its chosen axis exactly vertical still gives a frame.
  Quadric v;
  v.s = Vec3(0.3, 0.4, 0.2);  // code 1: longest (y) ... make it vertical
  v.R = so3::Exp(Vec3(M_PI / 2, 0, 0));  // maps y to z
  REQUIRE(orientation_prior_target(1, v, Vec3(0, 0, 1), p, &t) == Status::kOk);
  REQUIRE(is_rotation(t.R_alpha));
}

TEST_CASE("factor evaluations do not allocate", "[factors][heap]") {
  const Intrinsics K = ref_K();
  Rng rng(37);
  Pose T = random_pose(rng);
  Quadric q;
  q.R = rng.rot();
  q.t = T * Vec3(0.5, 0.2, 3.0);
  q.s = Vec3(0.4, 0.6, 0.5);
  FactorParams p;
  BoxEval be;
  OdometryEval oe;
  Prior3Eval pe;
  OrientationTarget ot;
  Box b;
  Eigen::Matrix<double, 4, 6> Jx;
  Eigen::Matrix<double, 4, 9> Jq;
  const long before = g_news;
  Status st = predict_box(T, q, K, &b, &Jx, &Jq);
  st = eval_box(T, q, K, b + Vec4(900, 1, 2, 3), border_mask(b, K, p.border_margin_px), p, &be);
  st = eval_odometry(T, T, Pose{}, odometry_sqrt_info(p), &oe);
  st = eval_size_prior(q, Vec3(0.3, 0.5, 0.7), Vec3::Ones(), &pe);
  st = eval_orientation_prior(q, Mat3::Identity(), Vec3(p.k_x, p.k_y, p.k_z), &pe);
  st = eval_centroid_prior(q, Vec3::Zero(), Vec3::Ones(), &pe);
  st = orientation_prior_target(2, q, Vec3(0, 0, 1), p, &ot);
  const double v = iou3d(q, retract(q, Vec9::Constant(0.1)));
  const long after = g_news;
  REQUIRE(after == before);
  REQUIRE(st == Status::kOk);
  // Control: the counter does see allocations.
  int* control = new int(3);
  REQUIRE(g_news == after + 1);
  delete control;
  REQUIRE(v > 0.0);
}

TEST_CASE("gravity-aligned size prior: axis 2 goes with the height", "[factors][size]") {
  // A refrigerator-like prior (0.35, 0.35 horizontal, 0.875 up) and a
  // quadric whose unobserved depth axis grew to 1.0 while its height is
  // 0.63: sorting all three would match 1.0 with the height.
  const SizePriorTarget t = size_prior_target_up(Vec3(0.35, 0.35, 0.875), Vec3(0.35, 0.35, 0.875), 1.0, 0.5);
  REQUIRE(t.s_hat == Vec3(0.35, 0.35, 0.875));
  REQUIRE(size_prior_target_up(Vec3(0.5, 0.2, 0.9), Vec3(0.5, 0.2, 0.9), 1.0, 0.5).s_hat == Vec3(0.2, 0.5, 0.9));
  Quadric q;
  q.s = Vec3(0.21, 1.0, 0.63);
  Prior3Eval up, sorted;
  REQUIRE(eval_size_prior(q, t.s_hat, t.sigma, &up, true) == Status::kOk);
  REQUIRE(eval_size_prior(q, t.s_hat, t.sigma, &sorted, false) == Status::kOk);
  REQUIRE(up.r(2) == Approx(std::log(0.63 / 0.875) / std::log1p(0.5)));
  REQUIRE(up.r(1) == Approx(std::log(1.0 / 0.35) / std::log1p(0.5)));
  REQUIRE(up.cost > 2.0 * sorted.cost);  // the grown depth axis is what costs now
  // Jacobian of the up form.
  Rng rng(35);
  for (int i = 0; i < 50; ++i) {
    const Quadric qr = random_quadric(rng);
    Prior3Eval e;
    REQUIRE(eval_size_prior(qr, t.s_hat, t.sigma, &e, true) == Status::kOk);
    const auto N = numeric_jacobian<3, 9>(qr, [&](const Quadric& qp) {
      Prior3Eval o;
      REQUIRE(eval_size_prior(qp, t.s_hat, t.sigma, &o, true) == Status::kOk);
      return Vec3(o.r);
    }, retract_quadric);
    REQUIRE(rel_err(e.J_q, N) < kTol);
  }
}
