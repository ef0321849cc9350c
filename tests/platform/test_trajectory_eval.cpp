// ATE with Horn alignment: a rigidly moved copy of a trajectory has zero ATE,
// a known offset gives a known RMSE, and association honours max_dt.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>

#include "objslam/platform/trajectory_eval.hpp"

using namespace objslam;
using namespace objslam::platform;

namespace {
std::vector<StampedPose> helix(int n) {
  std::vector<StampedPose> v;
  for (int i = 0; i < n; ++i) {
    StampedPose p;
    p.t = 100.0 + 0.1 * i;
    const double a = 0.3 * i;
    p.T_w_c.t = Vec3(std::cos(a), std::sin(a), 0.05 * i);
    p.T_w_c.R = so3::Exp(Vec3(0.01 * i, -0.02 * i, 0.3 * i));
    v.push_back(p);
  }
  return v;
}
}  // namespace

TEST_CASE("ATE: rigid motion of the estimate is aligned away") {
  const auto gt = helix(30);
  Pose M;
  M.R = so3::Exp(Vec3(0.4, -1.1, 2.0));
  M.t = Vec3(3, -2, 5);
  auto est = gt;
  for (auto& p : est) {
    p.T_w_c = M * p.T_w_c;
    p.t += 0.005;  // within max_dt
  }
  AteResult r;
  REQUIRE(compute_ate(gt, est, r));
  REQUIRE(r.pairs == 30);
  REQUIRE(r.rmse < 1e-9);
  // The recovered alignment is M^-1.
  const Pose I = r.T_gt_est * M;
  REQUIRE((I.R - Mat3::Identity()).norm() < 1e-9);
  REQUIRE(I.t.norm() < 1e-9);
}

TEST_CASE("ATE: alternating offsets give their RMSE; max_dt excludes pairs") {
  const auto gt = helix(40);
  auto est = gt;
  // +/- d along z alternately: the alignment cannot remove it (mean zero).
  const double d = 0.1;
  for (std::size_t i = 0; i < est.size(); ++i) est[i].T_w_c.t.z() += (i % 2 ? d : -d);
  AteResult r;
  REQUIRE(compute_ate(gt, est, r));
  REQUIRE(std::abs(r.rmse - d) < 2e-3);
  for (auto& p : est) p.t += 0.05;  // beyond 0.02 s
  REQUIRE_FALSE(compute_ate(gt, est, r));
}

TEST_CASE("TUM trajectory: write atomically and read back; bad lines name file:line") {
  const auto gt = helix(5);
  const std::string path = "/tmp/objslam_platform_test_traj.txt";
  std::string err;
  REQUIRE(write_tum_trajectory(path, gt, true, &err));
  std::vector<StampedPose> back;
  REQUIRE(read_tum_trajectory(path, back, &err));
  REQUIRE(back.size() == 5);
  REQUIRE(std::abs(back[3].t - gt[3].t) < 1e-6);
  REQUIRE((back[3].T_w_c.t - gt[3].T_w_c.t).norm() < 1e-5);
  REQUIRE((back[3].T_w_c.R - gt[3].T_w_c.R).norm() < 1e-5);
  std::FILE* f = std::fopen(path.c_str(), "a");
  REQUIRE(f);
  std::fprintf(f, "1.0 2.0 oops\n");
  std::fclose(f);
  REQUIRE_FALSE(read_tum_trajectory(path, back, &err));
  REQUIRE(err == path + ":7: expected 8 numbers: t tx ty tz qx qy qz qw");
  std::remove(path.c_str());
}
