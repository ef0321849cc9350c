// Report figures: PNGs of the requested size with the requested content.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "objslam/core/geometry/so3.hpp"
#include "objslam/eval/plot.hpp"
#include "test_support.hpp"

using namespace objslam;
using namespace objslam::sim;
using namespace objslam::eval;

namespace {

// Pixels exactly of colour c (BGR image).
int count_colour(const cv::Mat& img, const Rgb& c) {
  int n = 0;
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
      n += p[0] == c.b && p[1] == c.g && p[2] == c.r;
    }
  return n;
}

int count_non_white(const cv::Mat& img) {
  int n = 0;
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
      n += !(p[0] == 255 && p[1] == 255 && p[2] == 255);
    }
  return n;
}

}  // namespace

TEST_CASE("top-down map PNG: size, trajectory, boxes and ellipses drawn", "[eval][plot]") {
  const std::string dir = objslam::test::make_temp_dir("objslam_plot");
  std::vector<GtObject> gt(2);
  gt[0].label = "table";
  gt[0].c = Vec3(1.0, 2.0, 0.4);
  gt[0].d = Vec3(1.6, 0.8, 0.75);
  gt[0].R = so3::Exp(Vec3(0, 0, 0.5));
  gt[1].label = "chair";
  gt[1].c = Vec3(-1.0, 0.0, 0.45);
  gt[1].d = Vec3(0.5, 0.5, 0.9);
  std::vector<EstObject> est(1);
  est[0].id = 4;
  est[0].label = "table";
  est[0].c = Vec3(1.1, 2.1, 0.4);
  est[0].a = Vec3(0.7, 0.45, 0.35);
  est[0].R = so3::Exp(Vec3(0.3, 0.1, 0.4));
  TopDownMap m = make_top_down(gt, est);
  m.title = "test map";
  m.width = 640;
  m.height = 480;
  PlotPolyline traj;
  traj.name = "estimate";
  traj.has_color = true;
  traj.color = Rgb{255, 0, 255};
  for (int k = 0; k <= 40; ++k) {
    const double s = 0.15 * k;
    traj.xyz.push_back(Vec3(2.5 * std::cos(s), 1.0 + 2.5 * std::sin(s), 1.2));
  }
  m.trajectories.push_back(traj);
  const std::string path = dir + "/map.png";
  Diagnostics wd;
  REQUIRE(write_top_down_png(path, m, wd));
  const cv::Mat img = cv::imread(path, cv::IMREAD_COLOR);
  REQUIRE(!img.empty());
  REQUIRE(img.cols == 640);
  REQUIRE(img.rows == 480);
  // The magenta trajectory (about 6 rad of a 2.5 m circle) is drawn thickly.
  REQUIRE(count_colour(img, traj.color) > 300);
  REQUIRE(count_non_white(img) > 3000);

  // Without the trajectory: no magenta left, the rest still drawn.
  m.trajectories.clear();
  REQUIRE(write_top_down_png(path, m, wd));
  const cv::Mat img2 = cv::imread(path, cv::IMREAD_COLOR);
  REQUIRE(count_colour(img2, traj.color) == 0);
  REQUIRE(count_non_white(img2) > 1000);

  TopDownMap bad;
  bad.width = 10;
  REQUIRE(!write_top_down_png(dir + "/bad.png", bad, wd));
  REQUIRE(wd.errors() == 1);
  REQUIRE(wd.items()[0].str().rfind(dir + "/bad.png: error: ", 0) == 0);
}

TEST_CASE("line plot PNG: size, series and band drawn", "[eval][plot]") {
  const std::string dir = objslam::test::make_temp_dir("objslam_plot");
  LinePlot p;
  p.title = "latency";
  p.x_label = "frame";
  p.y_label = "ms";
  p.width = 800;
  p.height = 500;
  Series a;
  a.name = "frontend";
  a.has_color = true;
  a.color = Rgb{0, 200, 0};
  Series b;
  b.name = "solver";
  b.has_color = true;
  b.color = Rgb{0, 0, 255};
  for (int k = 0; k < 100; ++k) {
    a.x.push_back(k);
    a.y.push_back(5.0 + std::sin(0.1 * k));
    b.x.push_back(k);
    b.y.push_back(12.0 + 0.05 * k);
    b.band.push_back(1.5);
  }
  a.y[50] = std::nan("");  // skipped, not drawn as garbage
  p.series = {a, b};
  const std::string path = dir + "/plot.png";
  Diagnostics wd;
  REQUIRE(write_line_plot_png(path, p, wd));
  const cv::Mat img = cv::imread(path, cv::IMREAD_COLOR);
  REQUIRE(!img.empty());
  REQUIRE(img.cols == 800);
  REQUIRE(img.rows == 500);
  REQUIRE(count_colour(img, a.color) > 300);
  REQUIRE(count_colour(img, b.color) > 300);
  // The band: blue at 25% over white.
  const Rgb band{191, 191, 255};
  int banded = 0;
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const cv::Vec3b q = img.at<cv::Vec3b>(y, x);
      banded += std::abs(q[0] - band.b) <= 2 && std::abs(q[1] - band.g) <= 2 && std::abs(q[2] - band.r) <= 2;
    }
  REQUIRE(banded > 2000);
}

TEST_CASE("IoU error figure from evaluation curves, mean and std", "[eval][plot]") {
  EvalResult r;
  IouCurve c1, c2;
  c1.est_id = 1;
  c1.label = "chair";
  c1.dt_s = {0.0, 1.0, 2.0};
  c1.iou_err = {0.8, 0.4, 0.2};
  c2.est_id = 2;
  c2.label = "tv";
  c2.dt_s = {0.0, 1.5};
  c2.iou_err = {0.6, 0.3};
  r.curves = {c1, c2};
  const Series m = mean_std_series(r.curves, 0.5);
  // Grid 0, .5, 1, 1.5, 2; c2 ends at 1.5 so t = 2 has c1 only.
  REQUIRE(m.x.size() == 5);
  REQUIRE(std::fabs(m.y[0] - 0.7) < 1e-12);
  REQUIRE(std::fabs(m.band[0] - 0.1) < 1e-12);
  REQUIRE(std::fabs(m.y[2] - 0.5) < 1e-12);   // 0.4 and (held) 0.6
  REQUIRE(std::fabs(m.y[3] - 0.35) < 1e-12);  // 0.4 and 0.3
  REQUIRE(std::fabs(m.y[4] - 0.2) < 1e-12);
  REQUIRE(m.band[4] == 0.0);
  const LinePlot p = iou_error_plot(r);
  REQUIRE(p.series.size() == 3);
  const std::string dir = objslam::test::make_temp_dir("objslam_plot");
  Diagnostics wd;
  REQUIRE(write_line_plot_png(dir + "/iou.png", p, wd));
  const cv::Mat img = cv::imread(dir + "/iou.png", cv::IMREAD_COLOR);
  REQUIRE(img.cols == p.width);
  REQUIRE(img.rows == p.height);

  const auto t = nice_ticks(-0.3, 2.7, 6);
  REQUIRE(t.front() >= -0.3);
  REQUIRE(t.back() <= 2.7 + 1e-12);
  REQUIRE(std::fabs((t[1] - t[0]) - 0.5) < 1e-12);
}
