// VideoCamera over a video file the test writes (MJPG in AVI), and the clean
// -ENODEV result for a missing file.
#include <catch2/catch.hpp>

#include <cerrno>
#include <cstdio>

#include <opencv2/videoio.hpp>

#include "objslam/platform/video_camera.hpp"

using namespace objslam;
using namespace objslam::platform;

TEST_CASE("video camera: missing file reports no device") {
  VideoCameraOptions o;
  o.path = "/tmp/objslam_no_such_video.avi";
  VideoCamera cam(o);
  REQUIRE(cam.start() == -ENODEV);
  REQUIRE(cam.last_error().find("cannot open") != std::string::npos);
  hal::RgbdFrame f;
  REQUIRE_FALSE(cam.read(f));
}

TEST_CASE("video camera: reads every frame of a file with file timestamps") {
  const std::string path = "/tmp/objslam_platform_test_video.avi";
  {
    cv::VideoWriter w(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10.0, cv::Size(64, 48));
    if (!w.isOpened()) {
      WARN("skipped: this OpenCV build cannot write MJPG/AVI");
      return;
    }
    for (int i = 0; i < 12; ++i) w.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar(20 * i, 100, 200 - 10 * i)));
  }
  VideoCameraOptions o;
  o.path = path;
  o.intrinsics = {50, 50, 32, 24, 0, 0};
  VideoCamera cam(o);
  REQUIRE(cam.start() == 0);
  hal::RgbdFrame f;
  int n = 0;
  std::int64_t last_t = -1;
  REQUIRE_FALSE(cam.at_end());
  while (cam.read(f)) {
    REQUIRE(f.colour.valid());
    REQUIRE(f.colour.width == 64);
    REQUIRE(f.intrinsics.width == 64);
    REQUIRE(f.intrinsics.fx == 50);
    REQUIRE(f.sequence == static_cast<std::uint64_t>(n));
    REQUIRE(f.t_ns > last_t);
    last_t = f.t_ns;
    ++n;
  }
  REQUIRE(n == 12);
  REQUIRE(cam.at_end());  // the end of the file, not a stall
  const auto s = cam.stats();
  REQUIRE(s.delivered == 12);
  REQUIRE(s.dropped_sequence == 0);
  REQUIRE(s.dropped_timestamp == 0);
  std::remove(path.c_str());
}
