// `objslam synth drift`: the drifting odometry against closed-form
// expectations (identity without drift, scaled length, heading after a known
// distance), determinism of the written bytes, gaps bridged by the ground
// truth's delta, and file:line errors for malformed input.
#include <Eigen/Geometry>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "objslam/io/tum.hpp"
#include "objslam/sim/synth.hpp"
#include "test_support.hpp"

namespace sy = objslam::sim::synth;
using objslam::Mat3;
using objslam::Pose;
using objslam::Vec3;
using objslam::sim::Diagnostic;
using objslam::sim::Diagnostics;
using objslam::sim::TimedPose;
using objslam::sim::TrajectoryRow;

using objslam::test::slurp;

namespace {

std::string tmp_dir(const std::string& name) {
  const std::string d = (std::filesystem::temp_directory_path() / ("objslam_test_drift_" + name)).string();
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}


void spit(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
}

sy::DriftOptions no_drift() {
  sy::DriftOptions o;
  o.scale = 0;
  o.yaw_per_m = 0;
  o.noise_trans = 0;
  o.noise_rot = 0;
  return o;
}

Mat3 rot(const Vec3& axis_angle) {
  const double a = axis_angle.norm();
  if (a == 0) return Mat3::Identity();
  return Eigen::AngleAxisd(a, axis_angle / a).toRotationMatrix();
}

/// A hand-held-like trajectory: translation and rotation about every axis.
std::vector<TimedPose> wiggly(int n) {
  std::vector<TimedPose> v;
  for (int i = 0; i < n; ++i) {
    const double s = 0.05 * i;
    TimedPose p;
    p.t_ns = 1'000'000'000LL + 33'333'333LL * i;
    p.pose.t = Vec3(1.0 + 0.7 * std::sin(s), -0.4 + 0.5 * std::cos(0.7 * s), 1.3 + 0.1 * std::sin(2.3 * s));
    p.pose.R = rot(Vec3(0.3 * std::sin(s), 0.2 + 0.4 * std::cos(1.3 * s), 1.1 * s));
    v.push_back(p);
  }
  return v;
}

/// Straight line along world x, `steps` equal steps over `length` metres,
/// camera looking along +x (rotated about world z by `yaw0`).
std::vector<TimedPose> line(int steps, double length, double yaw0 = 0) {
  std::vector<TimedPose> v;
  for (int i = 0; i <= steps; ++i) {
    TimedPose p;
    p.t_ns = 2'000'000'000LL + 10'000'000LL * i;
    p.pose.R = rot(Vec3(0, 0, yaw0)) * rot(Vec3(-M_PI / 2, 0, 0));  // some camera tilt: z_cam not = world z
    p.pose.t = Vec3(0.5, 0.25, 1.2) + rot(Vec3(0, 0, yaw0)) * Vec3(length * i / steps, 0, 0);
    v.push_back(p);
  }
  return v;
}

double max_pose_diff(const std::vector<TrajectoryRow>& a, const std::vector<TimedPose>& b) {
  REQUIRE(a.size() == b.size());
  double m = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    REQUIRE(a[i].t_ns == b[i].t_ns);
    m = std::max(m, (a[i].T_w_c.t - b[i].pose.t).cwiseAbs().maxCoeff());
    m = std::max(m, (a[i].T_w_c.R - b[i].pose.R).cwiseAbs().maxCoeff());
  }
  return m;
}

/// Heading of the camera's "forward" in the world x-y plane, relative to a
/// reference rotation: the yaw of R * R_ref^T about world z.
double yaw_between(const Mat3& R, const Mat3& R_ref) {
  const Mat3 D = R * R_ref.transpose();
  return std::atan2(D(1, 0), D(0, 0));
}

std::string tum_text(const std::vector<TimedPose>& v) {
  std::vector<TrajectoryRow> rows;
  for (const auto& p : v) rows.push_back({p.t_ns, p.pose});
  return objslam::sim::trajectory_text(rows);
}

}  // namespace

TEST_CASE("synth drift: no drift and no noise reproduces the input poses", "[synth][drift]") {
  const auto gt = wiggly(400);
  const auto odo = sy::drift_trajectory(gt, no_drift());
  REQUIRE(max_pose_diff(odo, gt) < 1e-9);
  // ... and is not trivially so: with drift the same input moves away.
  sy::DriftOptions d = no_drift();
  d.scale = 0.02;
  REQUIRE(max_pose_diff(sy::drift_trajectory(gt, d), gt) > 1e-3);
}

TEST_CASE("synth drift: scale 0.02 on a straight 1 m line gives 1.02 m", "[synth][drift]") {
  sy::DriftOptions o = no_drift();
  o.scale = 0.02;
  for (double yaw0 : {0.0, 0.7}) {
    const auto gt = line(100, 1.0, yaw0);
    const auto odo = sy::drift_trajectory(gt, o);
    REQUIRE(odo.size() == gt.size());
    REQUIRE((odo.front().T_w_c.t - gt.front().pose.t).norm() == 0);  // starts at the first ground-truth pose
    const Vec3 d = odo.back().T_w_c.t - odo.front().T_w_c.t;
    REQUIRE(d.norm() == Approx(1.02).margin(1e-9));
    // still along the line (no yaw drift asked for), rotations untouched
    REQUIRE((d.normalized() - (gt.back().pose.t - gt.front().pose.t).normalized()).norm() < 1e-9);
    REQUIRE((odo.back().T_w_c.R - gt.back().pose.R).cwiseAbs().maxCoeff() < 1e-9);
  }
}

TEST_CASE("synth drift: yaw-per-m gives the expected heading after a known distance", "[synth][drift]") {
  sy::DriftOptions o = no_drift();
  o.yaw_per_m = 0.02;
  const int steps = 200;
  const double length = 2.5, delta = o.yaw_per_m * length / steps;
  const auto gt = line(steps, length, 0.3);
  const auto odo = sy::drift_trajectory(gt, o);
  // Heading error about world z after L metres: yaw_per_m * L.
  for (int i : {0, 50, 100, steps}) {
    INFO("step " << i);
    const double travelled = length * i / steps;
    REQUIRE(yaw_between(odo[static_cast<std::size_t>(i)].T_w_c.R, gt[static_cast<std::size_t>(i)].pose.R) ==
            Approx(o.yaw_per_m * travelled).margin(1e-12));
    // the rotation differs from the ground truth's only about world z
    const Mat3 D = odo[static_cast<std::size_t>(i)].T_w_c.R * gt[static_cast<std::size_t>(i)].pose.R.transpose();
    REQUIRE(std::fabs(D(2, 2) - 1.0) < 1e-12);
  }
  // Position: step k goes along the heading before it, (k - 1) * delta off the line.
  Vec3 expect = gt.front().pose.t;
  const Vec3 step = (gt[1].pose.t - gt[0].pose.t);
  for (int k = 1; k <= steps; ++k) expect += rot(Vec3(0, 0, (k - 1) * delta)) * step;
  REQUIRE((odo.back().T_w_c.t - expect).norm() < 1e-9);
  REQUIRE((odo.back().T_w_c.t - gt.back().pose.t).norm() > 0.02);  // the drift is visible
}

TEST_CASE("synth drift: same seed gives identical bytes, another seed different ones", "[synth][drift]") {
  const std::string dir = tmp_dir("seed");
  const std::string in = dir + "/groundtruth.txt";
  spit(in, tum_text(wiggly(300)));
  sy::DriftOptions o;  // defaults: scale 0.02, yaw 0.02 rad/m, 0.5 mm / 0.5 mrad noise
  auto run = [&](std::uint64_t seed, const std::string& name) {
    o.seed = seed;
    Diagnostics diag;
    REQUIRE(sy::drift_file(in, dir + "/" + name, o, diag));
    REQUIRE(diag.items().empty());
    return slurp(dir + "/" + name);
  };
  const std::string a = run(1, "a.txt"), b = run(1, "b.txt"), c = run(2, "c.txt");
  REQUIRE(!a.empty());
  REQUIRE(a == b);
  REQUIRE(a != c);
  // The noise is per step and small: seeds differ by millimetres, not metres.
  std::vector<TimedPose> pa, pc;
  Diagnostics d2;
  REQUIRE(objslam::sim::read_tum_trajectory(dir + "/a.txt", pa, d2));
  REQUIRE(objslam::sim::read_tum_trajectory(dir + "/c.txt", pc, d2));
  REQUIRE(pa.size() == 300);
  REQUIRE(pc.size() == 300);
  const double off = (pa.back().pose.t - pc.back().pose.t).norm();
  REQUIRE(off > 1e-4);
  REQUIRE(off < 0.1);
  // Zero noise: the seed does not matter.
  o.noise_trans = o.noise_rot = 0;
  REQUIRE(run(1, "d.txt") == run(7, "e.txt"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("synth drift: a gap in the input is bridged by the ground truth's delta", "[synth][drift]") {
  // 10 rows at 100 Hz, a 4 s gap with 0.6 m and 0.5 rad of motion, 10 more rows.
  std::vector<TimedPose> gt = line(9, 0.09);
  std::vector<TimedPose> after = line(9, 0.09);
  for (auto& p : after) {
    p.t_ns += 4'000'000'000LL;
    p.pose.R = rot(Vec3(0, 0, 0.5)) * p.pose.R;
    p.pose.t = Vec3(0.6, 0.3, 0.1) + rot(Vec3(0, 0, 0.5)) * p.pose.t;
  }
  gt.insert(gt.end(), after.begin(), after.end());
  {
    const auto odo = sy::drift_trajectory(gt, no_drift());
    REQUIRE(max_pose_diff(odo, gt) < 1e-9);  // timestamps kept, across the gap as well
  }
  sy::DriftOptions o = no_drift();
  o.scale = 0.02;
  const auto odo = sy::drift_trajectory(gt, o);
  REQUIRE(odo.size() == 20);
  const auto rel = [](const Pose& a, const Pose& b) { return a.inverse() * b; };
  const Pose g = rel(gt[9].pose, gt[10].pose), e = rel(odo[9].T_w_c, odo[10].T_w_c);
  REQUIRE(g.t.norm() > 0.5);
  REQUIRE((e.t - 1.02 * g.t).norm() < 1e-9);  // the gap's step is the gt delta, scaled like any other step
  REQUIRE((e.R - g.R).cwiseAbs().maxCoeff() < 1e-9);
  REQUIRE(odo[10].t_ns == gt[10].t_ns);
}

TEST_CASE("synth drift: a malformed line is an error naming the file and the line", "[synth][drift]") {
  const std::string dir = tmp_dir("bad");
  const std::string in = dir + "/groundtruth.txt", out = dir + "/odometry.txt";
  spit(in,
       "# timestamp tx ty tz qx qy qz qw\n"
       "1.00 0 0 0 0 0 0 1\n"
       "1.01 0.01 0 0 0 0 0 1\n"
       "1.02 0.02 0 0 0 0 1\n"  // line 4: 7 fields
       "1.03 0.03 0 zero 0 0 0 1\n"  // line 5: not a number
       "1.04 0.04 0 0 0 0 0 1\n");
  Diagnostics diag;
  REQUIRE_FALSE(sy::drift_file(in, out, sy::DriftOptions{}, diag));
  REQUIRE(diag.errors() == 2);
  REQUIRE(diag.items()[0].file == in);
  REQUIRE(diag.items()[0].line == 4);
  REQUIRE(diag.items()[0].str().find(in + ":4: error:") == 0);
  REQUIRE(diag.items()[1].line == 5);
  REQUIRE(diag.items()[1].str().find(in + ":5: error:") == 0);
  REQUIRE_FALSE(std::filesystem::exists(out));  // nothing written

  // --skip-bad-lines: warnings, the other 3 rows composed.
  sy::DriftOptions skip;
  skip.skip_bad_lines = true;
  Diagnostics d2;
  REQUIRE(sy::drift_file(in, out, skip, d2));
  REQUIRE(d2.errors() == 0);
  REQUIRE(d2.warnings() == 2);
  std::vector<TimedPose> p;
  REQUIRE(objslam::sim::read_tum_trajectory(out, p, d2));
  REQUIRE(p.size() == 3);

  // A repeated timestamp (real TUM ground truth has them) is a warning naming
  // the line; the first row is kept, as every reader of the file does.
  spit(in,
       "1.00 0 0 0 0 0 0 1\n"
       "1.01 0.01 0 0 0 0 0 1\n"
       "1.01 0.02 0 0 0 0 0 1\n"
       "1.02 0.03 0 0 0 0 0 1\n");
  Diagnostics dd;
  REQUIRE(sy::drift_file(in, out, no_drift(), dd));
  REQUIRE(dd.errors() == 0);
  REQUIRE(dd.warnings() == 1);
  REQUIRE(dd.items()[0].str().find(in + ":3: warning: duplicated timestamp") == 0);
  p.clear();
  REQUIRE(objslam::sim::read_tum_trajectory(out, p, d2));
  REQUIRE(p.size() == 3);
  REQUIRE(p[1].pose.t.x() == Approx(0.01).margin(1e-9));

  // A missing file and an empty one are errors naming the file.
  Diagnostics d3;
  REQUIRE_FALSE(sy::drift_file(dir + "/absent.txt", out, sy::DriftOptions{}, d3));
  REQUIRE(d3.errors() >= 1);
  REQUIRE(d3.items()[0].file == dir + "/absent.txt");
  spit(dir + "/empty.txt", "# nothing\n");
  Diagnostics d4;
  REQUIRE_FALSE(sy::drift_file(dir + "/empty.txt", out, sy::DriftOptions{}, d4));
  REQUIRE(d4.items().at(0).file == dir + "/empty.txt");
  std::filesystem::remove_all(dir);
}
