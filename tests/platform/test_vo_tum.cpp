// RGB-D visual odometry on the real TUM fr3/cabinet subsample (58 frames,
// ~0.67 s apart, nearly textureless). Bound measured honestly: the default
// mode (ICP, PnP fallback) gives ATE RMSE 0.240 m over 8.3 m of path
// (docs/PLATFORM.md); the test requires < 0.30 m (25 % margin for OpenCV
// thread-count/ordering differences) and every frame tracked.
#include <catch2/catch.hpp>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "objslam/io/ate.hpp"
#include "objslam/io/tum.hpp"
#include "objslam/platform/rgbd_odometry.hpp"
#include "test_support.hpp"

using namespace objslam;
using namespace objslam::platform;

TEST_CASE("rgbd odometry on TUM fr3/cabinet: ATE RMSE bound") {
  OBJSLAM_REQUIRE_SHARED();
  const std::string dir = objslam::test::shared_dir() + "/data/tum_fr3_cabinet";
  std::vector<io::TimedAssociation> frames;
  std::vector<io::TimedPose> gt;
  io::Diagnostics diag;
  REQUIRE(io::read_tum_associations(dir + "/associate.txt", frames, diag));
  REQUIRE(io::read_tum_trajectory(dir + "/groundtruth.txt", gt, diag));
  REQUIRE(diag.items().empty());
  REQUIRE(frames.size() == 58);

  RgbdOdometry vo;
  std::vector<io::TimedPose> est, still;
  std::size_t valid = 0;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    cv::Mat bgr = cv::imread(dir + "/" + frames[k].rgb, cv::IMREAD_COLOR);
    cv::Mat dep = cv::imread(dir + "/" + frames[k].depth, cv::IMREAD_UNCHANGED);
    REQUIRE(!bgr.empty());
    REQUIRE(dep.type() == CV_16UC1);
    hal::RgbdFrame f;
    f.t_ns = frames[k].t_rgb_ns;
    f.colour = {hal::ColourView::Format::kBGR8, bgr.data, bgr.cols, bgr.rows, bgr.step};
    f.depth.kind = DepthView::Kind::kRawU16;
    f.depth.data = dep.data;
    f.depth.width = dep.cols;
    f.depth.height = dep.rows;
    f.depth.stride_bytes = dep.step;
    f.depth.metres_per_unit = 1.0 / 5000.0;
    f.intrinsics = {535.4, 539.2, 320.1, 247.6, bgr.cols, bgr.rows};
    hal::OdometryMeasurement m;
    const bool ok = vo.update(f, m);
    REQUIRE(ok == m.valid);
    REQUIRE(m.pose.allFinite());
    REQUIRE(m.covariance.allFinite());
    valid += m.valid;
    est.push_back({frames[k].t_rgb_ns, m.pose, 0});
    still.push_back({frames[k].t_rgb_ns, Pose::Identity(), 0});
    // Perturb the "still" baseline a little so the alignment is not degenerate.
    still.back().pose.t = Vec3(1e-3 * static_cast<double>(k % 3), 1e-3 * static_cast<double>(k % 5), 0);
  }
  const io::AteStats ate = io::ate(est, gt), baseline = io::ate(still, gt);
  REQUIRE(ate.valid);
  REQUIRE(baseline.valid);
  REQUIRE(ate.pairs == 58);
  REQUIRE(valid == 58);
  CAPTURE(ate.rmse, baseline.rmse);
  REQUIRE(ate.rmse < 0.30);
  REQUIRE(ate.rmse < 0.25 * baseline.rmse);  // far better than not moving at all
}

TEST_CASE("rgbd odometry refuses frames without depth or intrinsics") {
  RgbdOdometry vo;
  std::vector<std::uint8_t> rgb(16 * 12 * 3, 100);
  hal::RgbdFrame f;
  f.colour = {hal::ColourView::Format::kRGB8, rgb.data(), 16, 12, 48};
  hal::OdometryMeasurement m;
  m.valid = true;
  REQUIRE_FALSE(vo.update(f, m));  // no depth, no intrinsics
  REQUIRE_FALSE(m.valid);
  REQUIRE(vo.stats().frames == 0);
}
