// objslam-vo-eval: runs the RGB-D visual odometry over a TUM-format RGB-D
// sequence and prints the ATE RMSE (Horn alignment, TUM semantics) against
// its groundtruth.txt.
//   objslam-vo-eval --data DIR [--mode icp+pnp|pnp+icp|pnp|icp] [--out est.txt]
//                   [--intrinsics fx,fy,cx,cy] [--depth-scale 5000]
// Exit status: 0 on success, 1 on bad input or too few evaluated frames.
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "objslam/apps/cli.hpp"
#include "objslam/io/ate.hpp"
#include "objslam/io/tum.hpp"
#include "objslam/io/writers.hpp"
#include "objslam/platform/rgbd_odometry.hpp"

using namespace objslam;
using namespace objslam::platform;

namespace {
int usage() {
  std::fprintf(stderr,
               "usage: objslam-vo-eval --data DIR [--mode icp+pnp|pnp+icp|pnp|icp] [--out est.txt]\n"
               "                       [--intrinsics fx,fy,cx,cy] [--depth-scale units_per_metre]\n"
               "                       [--kf metres,degrees] [--icp levels,iterations,depth_diff_m]\n"
               "defaults: TUM fr3 intrinsics 535.4,539.2,320.1,247.6, depth scale 5000\n");
  return 1;
}
}  // namespace

int main(int argc, char** argv) {
  std::string data, out_path, mode = "icp+pnp";
  double kf_t = -1, kf_r = -1, ddiff = -1;
  int levels = -1, iters = -1;
  double fx = 535.4, fy = 539.2, cx = 320.1, cy = 247.6, depth_scale = 5000.0;
  // A value read with sscanf(format) into its n targets.
  const auto scan = [](const char* format, int n, auto... dst) {
    return [=](const std::string& v, std::string*) { return std::sscanf(v.c_str(), format, dst...) == n; };
  };
  cli::Parser p("objslam-vo-eval");
  p.text("--data", &data)
      .text("--out", &out_path)
      .text("--mode", &mode)
      .value("--kf", scan("%lf,%lf", 2, &kf_t, &kf_r))
      .value("--icp", scan("%d,%d,%lf", 3, &levels, &iters, &ddiff))
      .value("--depth-scale", cli::real(&depth_scale, [](double x) { return x > 0; }, "must be a positive number"))
      .value("--intrinsics", scan("%lf,%lf,%lf,%lf", 4, &fx, &fy, &cx, &cy));
  const cli::Parser::Result parsed = p.parse(argc, argv);
  if (parsed == cli::Parser::Result::kError) p.print_error(stderr);
  if (parsed != cli::Parser::Result::kOk || data.empty()) return usage();
  RgbdOdometryOptions opt;
  if (mode == "pnp") opt.mode = RgbdOdometryOptions::Mode::kPnpOnly;
  else if (mode == "icp") opt.mode = RgbdOdometryOptions::Mode::kIcpOnly;
  else if (mode == "pnp+icp") opt.mode = RgbdOdometryOptions::Mode::kPnpThenIcp;
  else if (mode != "icp+pnp") return usage();
  if (kf_t >= 0) opt.keyframe_translation_m = kf_t;
  if (kf_r >= 0) opt.keyframe_rotation_deg = kf_r;
  if (levels > 0) opt.icp_levels = levels;
  if (iters > 0) opt.icp_iterations = iters;
  if (ddiff > 0) opt.icp_max_depth_diff_m = ddiff;

  // Bad lines are warnings "file:line: ..." and skipped (as objslam run's
  // readers do); an unreadable file is an error.
  io::Diagnostics diag;
  std::vector<io::TimedAssociation> frames;
  std::vector<io::TimedPose> gt;
  const bool read = io::read_tum_associations(data + "/associate.txt", frames, diag) &&
                    io::read_tum_trajectory(data + "/groundtruth.txt", gt, diag);
  diag.print();
  if (!read) return 1;
  RgbdOdometry vo(opt);
  std::vector<io::TrajectoryRow> est;
  double ms_total = 0;
  std::size_t valid = 0;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const auto& f = frames[k];
    cv::Mat bgr = cv::imread(data + "/" + f.rgb, cv::IMREAD_COLOR);
    cv::Mat dep = cv::imread(data + "/" + f.depth, cv::IMREAD_UNCHANGED);
    if (bgr.empty() || dep.empty() || dep.type() != CV_16UC1) {
      std::fprintf(stderr, "%s/associate.txt:%ld: cannot read %s or %s (16-bit depth)\n", data.c_str(), f.line,
                   f.rgb.c_str(), f.depth.c_str());
      return 1;
    }
    hal::RgbdFrame fr;
    fr.t_ns = f.t_rgb_ns;
    fr.sequence = k;
    fr.colour.format = hal::ColourView::Format::kBGR8;
    fr.colour.data = bgr.data;
    fr.colour.width = bgr.cols;
    fr.colour.height = bgr.rows;
    fr.colour.stride_bytes = bgr.step;
    fr.depth.kind = DepthView::Kind::kRawU16;
    fr.depth.data = dep.data;
    fr.depth.width = dep.cols;
    fr.depth.height = dep.rows;
    fr.depth.stride_bytes = dep.step;
    fr.depth.metres_per_unit = 1.0 / depth_scale;
    fr.intrinsics = {fx, fy, cx, cy, bgr.cols, bgr.rows};
    hal::OdometryMeasurement m;
    const auto t0 = std::chrono::steady_clock::now();
    vo.update(fr, m);
    ms_total += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (m.valid) ++valid;
    est.push_back({f.t_rgb_ns, m.pose});  // lost frames keep their predicted pose (TUM: every frame counts)
  }
  io::Diagnostics wd;
  if (!out_path.empty() && !io::write_trajectory(out_path, est, wd)) {
    wd.print(stderr);
    return 1;
  }
  std::vector<io::TimedPose> est_poses;
  for (const auto& r : est) est_poses.push_back({r.t_ns, r.T_w_c, 0});
  const io::AteStats ate = io::ate(est_poses, gt);
  if (!ate.valid) {
    std::fprintf(stderr, "fewer than 3 estimated frames associate with the ground truth\n");
    return 1;
  }
  const auto& s = vo.stats();
  std::printf("frames %zu  valid %zu  lost %llu  keyframes %llu  icp %llu  pnp-only %llu\n", frames.size(), valid,
              static_cast<unsigned long long>(s.lost), static_cast<unsigned long long>(s.keyframes),
              static_cast<unsigned long long>(s.icp_used), static_cast<unsigned long long>(s.pnp_used));
  std::printf("ATE RMSE %.4f m  mean %.4f  median %.4f  max %.4f  (%zu pairs, mode %s)\n", ate.rmse, ate.mean,
              ate.median, ate.max, ate.pairs, mode.c_str());
  std::printf("time per frame %.1f ms\n", frames.empty() ? 0.0 : ms_total / static_cast<double>(frames.size()));
  return 0;
}
