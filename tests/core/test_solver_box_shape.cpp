// A table seen from an orbit: with its boxes fitted by the box model it comes
// out at its true centre and half-extents; the same boxes fitted by an
// ellipsoid inflate it (the cause of the tables' centroid and size errors,
// docs/GEOMETRY.md "Box-shaped landmarks").
#include <catch2/catch.hpp>

#include <cmath>
#include <memory>
#include <vector>

#include "objslam/core/solver/solver.hpp"
#include "objslam/solverbench/solver_scene.hpp"

using namespace objslam;

namespace {

struct Fit {
  Quadric q;
  double centre_err = 0, size_err = 0;
};

// Batch solve of one landmark from boxes of `truth` seen by 8 cameras on a
// half orbit at 2.5 m, 0.6 m above the table top, poses held by strong
// odometry and the gauge; the landmark starts 20 % too large and 10 cm off.
Fit fit_table(const Quadric& truth, QuadricShape model) {
  FactorParams fp;
  fp.box_kernel = RobustKernel::kNone;
  SolverParams sp;
  sp.max_iterations_batch = 100;
  sp.mature_min_observations = 1;
  sp.mature_min_parallax_deg = 0;
  const Intrinsics K = solverbench::scene_intrinsics();
  auto s = std::make_unique<Solver>();
  REQUIRE(s->init(Solver::Mode::kBatch, sp, fp, K) == Status::kOk);
  std::vector<Pose> T;
  for (int k = 0; k < 8; ++k) {
    const double a = -1.5 + 0.4 * k;
    const Vec3 c = truth.t + Vec3(2.5 * std::cos(a), 2.5 * std::sin(a), 0.6);
    const Vec3 d = truth.t - c;
    T.push_back(solverbench::camera_pose(c, std::atan2(d.y(), d.x()), std::atan2(d.z(), d.head<2>().norm())));
    const Pose u = k > 0 ? T[k - 1].inverse() * T[k] : Pose{};
    REQUIRE(s->add_keyframe(1000 * k, T[k], u, Mat6::Identity() * 1e8) == k);
  }
  Quadric q0 = truth;
  q0.shape = model;
  q0.s *= 1.2;
  q0.t += Vec3(0.1, -0.05, 0.05);
  REQUIRE(s->add_landmark(1, q0, LandmarkPriors{}) == Status::kOk);
  for (int k = 0; k < 8; ++k) {
    Box b;
    REQUIRE(predict_box(T[k], truth, K, &b) == Status::kOk);
    REQUIRE(s->add_observation(k, 1, b, BoxMask{}) == Status::kOk);
  }
  s->optimize();
  Fit f;
  REQUIRE(s->landmark(1, &f.q));
  f.centre_err = (f.q.t - truth.t).norm();
  f.size_err = (f.q.s - truth.s).norm();
  return f;
}

}  // namespace

TEST_CASE("a box-shaped table is recovered by the box model and inflated by an ellipsoid", "[solver][boxshape]") {
  Quadric table;
  table.shape = QuadricShape::kBox;
  table.R = so3::Exp(Vec3(0, 0, 0.3));
  table.t = Vec3(1.0, 3.0, 0.375);
  table.s = Vec3(0.8, 0.45, 0.375);  // a 1.6 x 0.9 x 0.75 m dining table
  const Fit box = fit_table(table, QuadricShape::kBox);
  const Fit ell = fit_table(table, QuadricShape::kEllipsoid);
  INFO("box model: centre " << box.centre_err << " m, size " << box.size_err << " m; ellipsoid: centre "
                            << ell.centre_err << " m, size " << ell.size_err << " m, s " << ell.q.s.transpose());
  REQUIRE(box.q.shape == QuadricShape::kBox);
  REQUIRE(box.centre_err < 1e-3);
  REQUIRE(box.size_err < 1e-3);
  // The ellipsoid has to grow to cover the corners' boxes.
  REQUIRE(ell.size_err > 0.1);
  REQUIRE(ell.q.s.prod() > 1.5 * table.s.prod());
}

