// The programs end to end: a run of objslam-live on a short video (the
// fixture ONNX model and classes) writes map.csv and trajectory.txt in the
// format of `objslam run` (the same io/ writers), and `objslam eval` reads
// that run with no error. The binaries' paths come from CMake
// (OBJSLAM_LIVE_EXE, OBJSLAM_EXE). The fixture model's boxes do not make a
// confirmed landmark from this static monocular video, so map.csv is the
// header alone: what is checked is that eval accepts the live run's files.
#include <sys/wait.h>

#include <catch2/catch.hpp>
#include <cstdlib>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include "io_test_util.hpp"
#include "test_support.hpp"

using objslam::test_io::TempDir;

namespace {
std::string first_line(const std::string& text) { return text.substr(0, text.find('\n')); }

/// Runs `cmd` with stderr to `log`; the exit status.
int run(const std::string& cmd, const std::string& log) {
  const int r = std::system((cmd + " > '" + log + "' 2>&1").c_str());
  return WIFEXITED(r) ? WEXITSTATUS(r) : -1;
}
}  // namespace

TEST_CASE("objslam eval reads a run of objslam-live with no error") {
  TempDir dir;
  const std::string src = objslam::test::source_dir();
  // Ground truth for eval: the smallest synthetic scene.
  REQUIRE(run(std::string("'") + OBJSLAM_EXE + "' synth --scene tiny --seed 1 --out '" + dir.file("ds") + "'",
              dir.file("synth.log")) == 0);
  // A 24-frame video (MJPG in AVI), as test_video_camera writes it.
  const std::string video = dir.file("v.avi");
  {
    cv::VideoWriter w(video, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10.0, cv::Size(64, 48));
    if (!w.isOpened()) {
      WARN("skipped: this OpenCV build cannot write MJPG/AVI");
      return;
    }
    for (int i = 0; i < 24; ++i) w.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar(10 * i, 100, 200 - 5 * i)));
  }
  const std::string live = dir.file("live");
  const int live_status =
      run(std::string("'") + OBJSLAM_LIVE_EXE + "' --camera 'video:" + video + "' --model '" + src +
              "/fixtures/models/tiny_yolov8.onnx' --classes '" + src + "/fixtures/models/tiny_yolov8.names'" +
              " --net-size 64,64 --save-every 10 --out '" + live + "'",
          dir.file("live.log"));
  INFO(dir.read("live.log"));
  REQUIRE(live_status == 0);
  REQUIRE(dir.read("live.log").find("24 frames") != std::string::npos);

  // The headers of `objslam run`'s files (io/writers.hpp).
  REQUIRE(first_line(dir.read("live/map.csv")) == "id,label,cx,cy,cz,ax,ay,az,qw,qx,qy,qz,observations");
  REQUIRE(first_line(dir.read("live/trajectory.txt")) == "# timestamp tx ty tz qx qy qz qw");

  const int eval_status = run(std::string("'") + OBJSLAM_EXE + "' eval --run '" + live + "' --dataset '" +
                                  dir.file("ds") + "' --json '" + dir.file("eval.json") + "' --quiet",
                              dir.file("eval.log"));
  const std::string eval_log = dir.read("eval.log");
  INFO(eval_log);
  REQUIRE(eval_status == 0);
  REQUIRE(eval_log.find(": error:") == std::string::npos);
  REQUIRE(dir.read("eval.json").find("\"ate_rmse_m\"") != std::string::npos);
}
