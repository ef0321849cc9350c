// Single-frame RGB-D initialisation on a synthetic depth map with a known
// answer, invalid pixels, an all-invalid box, border refusal; monocular
// initialisation from a class prior; ray triangulation.
#include <catch2/catch.hpp>

#include <Eigen/Geometry>
#include <cmath>
#include <cstring>
#include <memory>
#include <random>
#include <vector>

#include "objslam/core/frontend/init.hpp"
#include "objslam/core/frontend/priors.hpp"
#include "core_test_util.hpp"

using namespace objslam;

namespace {

Intrinsics intr() { return objslam::test::pinhole(500, 480, 319.5, 239.5, 640, 480); }

struct Scene {
  std::vector<float> d;
  DepthView view;
};

// Box u in [100, 220], v in [80, 160]: left half (u < 160) at 2.0 m, right half at 2.4 m, background 5 m;
// inside the box 5 % NaN, 5 % zero and 3 % spurious 5 m pixels.
std::unique_ptr<Scene> render(const Intrinsics& K, bool all_invalid) {
  auto s = std::make_unique<Scene>();
  s->d.assign(static_cast<std::size_t>(K.width * K.height), 5.0f);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u01(0, 1);
  for (int v = 80; v <= 160; ++v)
    for (int u = 100; u <= 220; ++u) {
      float z = u < 160 ? 2.0f : 2.4f;
      const double r = u01(rng);
      if (r < 0.05) z = NAN;
      else if (r < 0.10) z = 0.0f;
      else if (r < 0.13) z = 5.0f;
      if (all_invalid) z = (u + v) % 2 ? NAN : 0.0f;
      s->d[static_cast<std::size_t>(v * K.width + u)] = z;
    }
  s->view = objslam::test::metres_view(s->d.data(), K);
  return s;
}

Pose test_pose() {
  // Camera looking along world +x, z up, slightly pitched down and yawed.
  Mat3 R0;
  R0.col(0) = Vec3(0, -1, 0);
  R0.col(1) = Vec3(0, 0, -1);
  R0.col(2) = Vec3(1, 0, 0);
  Pose T;
  T.R = so3::Exp(Vec3(0, 0, 0.7)) * R0 * so3::Exp(Vec3(-0.2, 0, 0.05));
  T.t = Vec3(1.0, 2.0, 1.3);
  return T;
}

void require_gravity_rectified(const Mat3& R, const Vec3& up) {
  REQUIRE((R.transpose() * R - Mat3::Identity()).norm() < 1e-12);
  REQUIRE(R.determinant() == Approx(1.0).epsilon(1e-12));
  REQUIRE((R.col(2) - up).norm() < 1e-12);
}

}  // namespace

TEST_CASE("RGB-D initialisation recovers the known centroid and size") {
  const Intrinsics K = intr();
  const auto sc = render(K, false);
  FrontendParams p;
  p.depth_max_samples = 4096;
  auto scratch = std::make_unique<DepthScratch>();
  const Pose T = test_pose();
  const Vec3 up(0, 0, 1);
  const Box box(100, 80, 220, 160);

  DepthStats st;
  REQUIRE(box_depth_stats(box, sc->view, p, scratch.get(), &st) == Status::kOk);
  REQUIRE(st.sampled <= 4096);
  REQUIRE(st.valid < st.sampled);     // NaN and zero were dropped
  REQUIRE(st.kept < st.valid);        // the 5 m outliers were filtered
  REQUIRE(st.min == Approx(2.0).margin(1e-6));
  REQUIRE(st.mean == Approx(2.2).margin(0.01));

  InitResult r;
  REQUIRE(init_from_depth(box, sc->view, K, T, up, p, scratch.get(), &r) == Status::kOk);
  REQUIRE(r.source == InitSource::kDepth);
  // The depth mean (2.2) is the visible surface; without a class prior the
  // depth semi-axis is the larger of the relief (mean - min = 0.2) and the
  // box's half width at the surface, and the centroid lies that far behind
  // the nearest surface point (min = 2.0).
  const double sw = 60.0 * 2.2 / K.fx;
  const double sd = std::fmax(0.2, sw);
  REQUIRE(sd > 0.2);  // this box: the half width decides
  const double z = r.distance;
  REQUIRE(z == Approx(2.0 + sd).margin(0.01));
  const Vec3 pc_true((160.0 - K.cx) / K.fx * z, (120.0 - K.cy) / K.fy * z, z);
  REQUIRE((r.q.t - T * pc_true).norm() < 0.02);
  REQUIRE(r.q.s[0] == Approx(sw).epsilon(0.01));                  // width
  REQUIRE(r.q.s[2] == Approx(40.0 * 2.2 / K.fy).epsilon(0.01));  // height
  REQUIRE(r.q.s[1] == Approx(sd).margin(0.01));                  // depth semi-axis
  // With a class prior the expected depth extent is its smaller horizontal
  // half-extent: a 1.0 x 0.8 m footprint puts the centroid 0.4 m behind.
  ClassPrior cp;
  cp.length = 1.0;
  cp.width = 0.8;
  cp.height = 0.5;
  InitResult rp;
  REQUIRE(init_from_depth(box, sc->view, K, T, up, p, scratch.get(), &rp, &cp) == Status::kOk);
  REQUIRE(rp.distance == Approx(2.4).margin(0.01));
  REQUIRE(rp.q.s[1] == Approx(0.4).margin(0.01));
  REQUIRE((rp.t_alpha - rp.q.t).norm() == 0.0);
  REQUIRE(r.s_o == r.q.s);
  REQUIRE(r.t_alpha == r.q.t);
  require_gravity_rectified(r.q.R, up);
  // The quadric's y axis is the viewing direction made horizontal.
  Vec3 f = T.R.col(2);
  f.z() = 0;
  REQUIRE((r.q.R.col(1) - f.normalized()).norm() < 1e-12);

  // Sample cap respected: 64 samples still work and give nearly the same mean.
  p.depth_max_samples = 64;
  p.depth_min_samples = 8;
  REQUIRE(box_depth_stats(box, sc->view, p, scratch.get(), &st) == Status::kOk);
  REQUIRE(st.sampled <= 64);
  REQUIRE(st.mean == Approx(2.2).margin(0.05));
}

TEST_CASE("RGB-D initialisation refuses all-invalid and border-touching boxes") {
  const Intrinsics K = intr();
  const auto sc = render(K, true);
  FrontendParams p;
  auto scratch = std::make_unique<DepthScratch>();
  const Pose T = test_pose();
  InitResult r;
  r.q.t = Vec3(7, 7, 7);
  REQUIRE(init_from_depth(Box(100, 80, 220, 160), sc->view, K, T, Vec3(0, 0, 1), p, scratch.get(), &r) ==
          Status::kNotFound);
  REQUIRE(r.q.t == Vec3(7, 7, 7));  // untouched
  REQUIRE(r.q.allFinite());
  DepthStats st;
  REQUIRE(box_depth_stats(Box(100, 80, 220, 160), sc->view, p, scratch.get(), &st) == Status::kNotFound);
  REQUIRE(st.valid == 0);
  REQUIRE(std::isfinite(st.mean));

  const auto good = render(K, false);
  // Touching left, top, right, bottom margins.
  const Box touching[4] = {Box(3, 80, 220, 160), Box(100, 5, 220, 160), Box(100, 80, 636, 160),
                           Box(100, 80, 220, 475)};
  for (const Box& b : touching) {
    REQUIRE(box_touches_border(b, K, p.border_margin_px));
    REQUIRE(init_from_depth(b, good->view, K, T, Vec3(0, 0, 1), p, scratch.get(), &r) == Status::kOutsideImage);
    REQUIRE(init_from_prior(b, K, T, Vec3(0, 0, 1), nullptr, p, &r) == Status::kOutsideImage);
  }
  REQUIRE_FALSE(box_touches_border(Box(100, 80, 220, 160), K, p.border_margin_px));
  // Bad input.
  REQUIRE(init_from_depth(Box(100, 80, NAN, 160), good->view, K, T, Vec3(0, 0, 1), p, scratch.get(), &r) ==
          Status::kInvalidInput);
  REQUIRE(init_from_depth(Box(100, 80, 220, 160), good->view, K, T, Vec3(0, 0, 0), p, scratch.get(), &r) ==
          Status::kInvalidInput);
  DepthView none;
  REQUIRE(init_from_depth(Box(100, 80, 220, 160), none, K, T, Vec3(0, 0, 1), p, scratch.get(), &r) ==
          Status::kInvalidInput);
}

TEST_CASE("monocular initialisation from the class prior and measurement-only size") {
  const Intrinsics K = intr();
  FrontendParams p;
  const Pose T = test_pose();
  const Vec3 up(0, 0, 1);
  ClassPrior cube;
  cube.name.set("box");
  cube.length = cube.width = cube.height = 0.5;
  // A 0.5 m cube 3 m away, seen fronto-parallel: 0.5 fx / 3 px wide, 0.5 fy / 3 px high.
  const double w = 0.5 * K.fx / 3.0, h = 0.5 * K.fy / 3.0;
  const Box b(300 - 0.5 * w, 200 - 0.5 * h, 300 + 0.5 * w, 200 + 0.5 * h);
  InitResult r;
  REQUIRE(init_from_prior(b, K, T, up, &cube, p, &r) == Status::kOk);
  REQUIRE(r.source == InitSource::kClassPrior);
  REQUIRE(r.distance == Approx(3.0).epsilon(1e-12));
  REQUIRE((r.q.t - T * Vec3((300 - K.cx) / K.fx * 3.0, (200 - K.cy) / K.fy * 3.0, 3.0)).norm() < 1e-9);
  REQUIRE(r.q.s == Vec3(0.25, 0.25, 0.25));
  require_gravity_rectified(r.q.R, up);

  // No prior: the larger side is default_object_size_m.
  REQUIRE(init_from_prior(b, K, T, up, nullptr, p, &r) == Status::kOk);
  REQUIRE(r.source == InitSource::kDefaultSize);
  REQUIRE(r.distance == Approx(K.fx / w * p.default_object_size_m).epsilon(1e-12));
  REQUIRE(r.q.s[0] == Approx(0.5 * p.default_object_size_m).epsilon(1e-12));
  REQUIRE(r.q.valid());

  // With a triangulated centroid.
  const Vec3 c = T * Vec3(0.1, 0.05, 2.5);
  REQUIRE(init_from_prior(b, K, T, up, &cube, p, &r, &c) == Status::kOk);
  REQUIRE(r.source == InitSource::kTriangulated);
  REQUIRE((r.q.t - c).norm() < 1e-12);
  REQUIRE(r.distance == Approx(2.5).epsilon(1e-12));
}

TEST_CASE("two-ray triangulation with parallax thresholds") {
  const Vec3 X(1.0, 2.0, 3.0);
  const Vec3 o1(0, 0, 0), o2(0.5, 0, 0);
  Vec3 p;
  REQUIRE(triangulate_rays(o1, X - o1, o2, X - o2, 0.1, 3.0, &p));
  REQUIRE((p - X).norm() < 1e-12);
  // Skew rays (ray 2 shifted along the common normal): midpoint of the closest points.
  const Vec3 d2 = (X - o2).normalized();
  const Vec3 off = (X - o1).cross(d2).normalized() * 0.02;
  REQUIRE(triangulate_rays(o1, X - o1, o2 + off, d2, 0.1, 3.0, &p));
  REQUIRE((p - (X + 0.5 * off)).norm() < 1e-9);
  // Too little baseline or angle.
  REQUIRE_FALSE(triangulate_rays(o1, X - o1, Vec3(0.05, 0, 0), X - Vec3(0.05, 0, 0), 0.1, 3.0, &p));
  REQUIRE_FALSE(triangulate_rays(o1, X - o1, o2, X - o2, 0.1, 20.0, &p));
  // Behind the cameras.
  REQUIRE_FALSE(triangulate_rays(o1, o1 - X, o2, o2 - X, 0.1, 3.0, &p));
}

TEST_CASE("box_center_depth: the median of the central patch; more than half must be valid") {
  const Intrinsics K = intr();
  // Box centre (200, 140), patch half-extents 10 x 6 px: a 7 x 7 grid at
  // u = 190, 193, 197, 200, 203, 207, 210 and v = 134 .. 146.
  const Box box(100, 80, 300, 200);
  std::vector<float> d(static_cast<std::size_t>(K.width * K.height), 3.0f);
  const DepthView view = objslam::test::metres_view(d.data(), K);
  const auto paint = [&](int u0, int u1, float z) {
    for (int v = 0; v < K.height; ++v)
      for (int u = u0; u <= u1; ++u) d[static_cast<std::size_t>(v * K.width + u)] = z;
  };
  FrontendParams p;
  double z = 0;
  REQUIRE(box_center_depth(box, view, p, &z) == Status::kOk);
  REQUIRE(z == 3.0);
  // A nearer surface on three of the seven columns: the median stays on the object.
  paint(0, 198, 1.0f);
  REQUIRE(box_center_depth(box, view, p, &z) == Status::kOk);
  REQUIRE(z == 3.0);
  // Those three columns invalid (28 of 49 valid), two more at 2 m: an even
  // count, the mean of the middle two.
  paint(0, 198, NAN);
  paint(199, 204, 2.0f);
  REQUIRE(box_center_depth(box, view, p, &z) == Status::kOk);
  REQUIRE(z == Approx(2.5));
  // Four columns invalid (21 valid): refused, also for depths beyond depth_max_m.
  paint(0, 201, NAN);
  REQUIRE(box_center_depth(box, view, p, &z) == Status::kNotFound);
  paint(0, 201, static_cast<float>(p.depth_max_m + 1.0));
  REQUIRE(box_center_depth(box, view, p, &z) == Status::kNotFound);
  paint(0, 201, 3.0f);
  REQUIRE(box_center_depth(box, view, p, &z) == Status::kOk);
  // Bad input.
  REQUIRE(box_center_depth(box, view, p, nullptr) == Status::kInvalidInput);
  REQUIRE(box_center_depth(Box(100, 80, NAN, 200), view, p, &z) == Status::kInvalidInput);
}
