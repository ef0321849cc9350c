// io's trajectory tools as objslam-vo-eval and objslam-live use them (they
// were platform/opencv/trajectory_eval before): ATE with Horn alignment (a
// rigidly moved copy has zero ATE, a known offset gives a known RMSE,
// association honours max_dt), the TUM trajectory round trip through the one
// writer and reader, and associate.txt.
#include <catch2/catch.hpp>

#include <cmath>

#include "io_test_util.hpp"
#include "objslam/io/ate.hpp"
#include "objslam/io/tum.hpp"
#include "objslam/io/writers.hpp"

using namespace objslam;
using namespace objslam::io;
using objslam::test_io::has_diag;
using objslam::test_io::TempDir;

namespace {
std::vector<TimedPose> helix(int n) {
  std::vector<TimedPose> v;
  for (int i = 0; i < n; ++i) {
    TimedPose p;
    p.t_ns = 100'000'000'000LL + 100'000'000LL * i;
    const double a = 0.3 * i;
    p.pose.t = Vec3(std::cos(a), std::sin(a), 0.05 * i);
    p.pose.R = so3::Exp(Vec3(0.01 * i, -0.02 * i, 0.3 * i));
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
    p.pose = M * p.pose;
    p.t_ns += 5'000'000;  // within max_dt
  }
  const AteStats r = ate(est, gt);
  REQUIRE(r.valid);
  REQUIRE(r.pairs == 30);
  REQUIRE(r.rmse < 1e-9);
  // The recovered alignment is M^-1.
  const Pose I = r.alignment * M;
  REQUIRE((I.R - Mat3::Identity()).norm() < 1e-9);
  REQUIRE(I.t.norm() < 1e-9);
}

TEST_CASE("ATE: alternating offsets give their RMSE; max_dt excludes pairs") {
  const auto gt = helix(40);
  auto est = gt;
  // +/- d along z alternately: the alignment cannot remove it (mean zero).
  const double d = 0.1;
  for (std::size_t i = 0; i < est.size(); ++i) est[i].pose.t.z() += (i % 2 ? d : -d);
  const AteStats r = ate(est, gt);
  REQUIRE(r.valid);
  REQUIRE(std::abs(r.rmse - d) < 2e-3);
  for (auto& p : est) p.t_ns += 50'000'000;  // beyond 0.02 s
  REQUIRE_FALSE(ate(est, gt).valid);
}

TEST_CASE("TUM trajectory: the writer's file reads back; bad lines name file:line") {
  const auto gt = helix(5);
  TempDir dir;
  const std::string path = dir.file("traj.txt");
  std::vector<TrajectoryRow> rows;
  for (const auto& p : gt) rows.push_back({p.t_ns, p.pose});
  Diagnostics wd;
  REQUIRE(write_trajectory(path, rows, wd));
  std::vector<TimedPose> back;
  Diagnostics diag;
  REQUIRE(read_tum_trajectory(path, back, diag));
  REQUIRE(diag.items().empty());
  REQUIRE(back.size() == 5);
  REQUIRE(back[3].t_ns == gt[3].t_ns);
  REQUIRE((back[3].pose.t - gt[3].pose.t).norm() < 1e-5);
  REQUIRE((back[3].pose.R - gt[3].pose.R).norm() < 1e-5);
  dir.write("bad.txt", dir.read("traj.txt") + "101.0 2.0 oops\n");
  back.clear();
  REQUIRE(read_tum_trajectory(dir.file("bad.txt"), back, diag));
  REQUIRE(back.size() == 5);
  REQUIRE(has_diag(diag, dir.file("bad.txt") + ":7: warning: expected 8 fields"));
}

TEST_CASE("associate.txt: four fields a line, both stamps exact; bad lines are skipped with file:line") {
  TempDir dir;
  dir.write("associate.txt",
            "# t_rgb rgb t_depth depth\n"
            "1305031102.175304 rgb/1305031102.175304.png 1305031102.160407 depth/1305031102.160407.png\n"
            "1305031102.211214 rgb/b.png x depth/b.png\n"
            "1305031102.275326 rgb/c.png 1305031102.262886 depth/c.png\n");
  std::vector<TimedAssociation> a;
  Diagnostics diag;
  REQUIRE(read_tum_associations(dir.file("associate.txt"), a, diag));
  REQUIRE(a.size() == 2);
  REQUIRE(a[0].t_rgb_ns == 1305031102175304000LL);
  REQUIRE(a[0].t_depth_ns == 1305031102160407000LL);
  REQUIRE(a[0].rgb == "rgb/1305031102.175304.png");
  REQUIRE(a[1].depth == "depth/c.png");
  REQUIRE(a[1].line == 4);
  REQUIRE(has_diag(diag, dir.file("associate.txt") + ":3: warning: depth timestamp 'x'"));
  REQUIRE_FALSE(read_tum_associations(dir.file("missing.txt"), a, diag));
}
