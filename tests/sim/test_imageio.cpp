// OpenCV image loading for dataset replay: the real fr3_cabinet frames, and
// missing / corrupt / wrong-size images reported with the file and skipped.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdio>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <stdlib.h>

#include "objslam/sim/image_io.hpp"
#include "test_support.hpp"

using namespace objslam;
using namespace objslam::sim;

namespace {
struct Tmp {
  std::string path;
  Tmp() {
    char t[] = "/tmp/objslam_imageio_XXXXXX";
    path = ::mkdtemp(t);
  }
  ~Tmp() {
    const std::string cmd = "rm -rf '" + path + "'";
    if (std::system(cmd.c_str()) != 0) std::fprintf(stderr, "cannot remove %s\n", path.c_str());
  }
  void write(const std::string& name, const std::string& s) const {
    std::FILE* f = std::fopen((path + "/" + name).c_str(), "wb");
    std::fwrite(s.data(), 1, s.size(), f);
    std::fclose(f);
  }
};
bool has(const Diagnostics& d, const std::string& prefix) {
  for (const auto& it : d.items())
    if (it.str().compare(0, prefix.size(), prefix) == 0) return true;
  return false;
}
}  // namespace

TEST_CASE("OpenCV loader: PNG colour/depth written by OpenCV read back exactly") {
  Tmp t;
  cv::Mat c(4, 5, CV_8UC3), g(4, 5, CV_8UC1), d(4, 5, CV_16UC1);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 5; ++x) {
      c.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<uchar>(x), static_cast<uchar>(y), 7);
      g.at<uchar>(y, x) = static_cast<uchar>(10 * x + y);
      d.at<std::uint16_t>(y, x) = static_cast<std::uint16_t>(1000 * x + y + 40000);
    }
  REQUIRE(cv::imwrite(t.path + "/c.png", c));
  REQUIRE(cv::imwrite(t.path + "/g.png", g));
  REQUIRE(cv::imwrite(t.path + "/d.png", d));
  OpenCvImageLoader L;
  ColourImage ci;
  DepthImage di;
  std::string err;
  REQUIRE(L.load_colour(t.path + "/c.png", ci, err));
  REQUIRE(ci.format == hal::ColourView::Format::kBGR8);
  REQUIRE(ci.width == 5);
  REQUIRE(ci.data[3 * (2 * 5 + 3) + 0] == 3);  // B = x at (x=3, y=2)
  REQUIRE(ci.data[3 * (2 * 5 + 3) + 1] == 2);
  REQUIRE(L.load_colour(t.path + "/g.png", ci, err));
  REQUIRE(ci.format == hal::ColourView::Format::kGray8);
  REQUIRE(ci.data[1 * 5 + 4] == 41);
  REQUIRE(L.load_depth(t.path + "/d.png", di, err));
  REQUIRE(di.data[3 * 5 + 4] == 44003);
  REQUIRE_FALSE(L.load_depth(t.path + "/c.png", di, err));
  REQUIRE(err == "depth image is not single-channel 16-bit");
  t.write("bad.jpg", "\xff\xd8\xff garbage");
  REQUIRE_FALSE(L.load_colour(t.path + "/bad.jpg", ci, err));
  REQUIRE(err.find("cannot decode") == 0);
  REQUIRE_FALSE(L.load_colour(t.path + "/none.png", ci, err));
  REQUIRE(err == "cannot open");
}

TEST_CASE("replay with OpenCV: wrong-size, corrupt and missing images are skipped with their file") {
  Tmp t;
  const std::string dir = t.path;
  std::system(("mkdir -p '" + dir + "/rgb' '" + dir + "/depth'").c_str());
  cv::Mat c(48, 64, CV_8UC3, cv::Scalar(1, 2, 3)), d(48, 64, CV_16UC1, cv::Scalar(5000));
  cv::Mat small(40, 64, CV_16UC1, cv::Scalar(5000));
  for (int k = 0; k < 3; ++k) {
    REQUIRE(cv::imwrite(dir + "/rgb/" + std::to_string(k) + ".png", c));
    REQUIRE(cv::imwrite(dir + "/depth/" + std::to_string(k) + ".png", k == 1 ? small : d));
  }
  t.write("rgb/3.png", "not a png");
  t.write("camera.csv", "fx,fy,cx,cy,width,height,depth_scale\n50,50,32,24,64,48,5000\n");
  t.write("rgb.txt", "1 rgb/0.png\n2 rgb/1.png\n3 rgb/2.png\n4 rgb/3.png\n5 rgb/4.png\n");
  t.write("depth.txt", "1 depth/0.png\n2 depth/1.png\n3 depth/2.png\n");
  t.write("detections.csv", "timestamp,label,score,xmin,ymin,xmax,ymax\n");
  Diagnostics diag;
  Dataset ds = load_dataset(dir, {}, diag);
  REQUIRE(ds.frames.size() == 5);
  OpenCvImageLoader L;
  Diagnostics pre;
  REQUIRE(check_dataset_images(ds, L, pre) == 3);
  REQUIRE(has(pre, dir + "/depth/1.png: warning: depth image is 64x40, camera expects 64x48; frame 1 will be skipped"));
  ReplayCamera cam(ds, &L, diag);
  REQUIRE(cam.start() == 0);
  hal::RgbdFrame f;
  std::vector<std::uint64_t> seq;
  while (cam.read(f)) {
    seq.push_back(f.sequence);
    REQUIRE(f.colour.format == hal::ColourView::Format::kBGR8);
    REQUIRE(f.depth.at(10, 10) == Approx(1.0).epsilon(1e-12));
  }
  REQUIRE(seq == std::vector<std::uint64_t>{0, 2});
  REQUIRE(has(diag, dir + "/depth/1.png: warning: depth image is 64x40, camera expects 64x48; frame 1 skipped"));
  REQUIRE(has(diag, dir + "/rgb/3.png: warning: cannot decode"));
  REQUIRE(has(diag, dir + "/rgb/4.png: warning: cannot open; frame 4 skipped"));
}

TEST_CASE("shared data: fr3_cabinet replays all 58 RGB-D frames with ground truth") {
  OBJSLAM_REQUIRE_SHARED();
  const std::string dir = objslam::test::shared_dir() + "/data/tum_fr3_cabinet";
  LoadOptions o;
  o.camera = "fr3";
  o.require_detections = false;
  Diagnostics diag;
  Dataset ds = load_dataset(dir, o, diag);
  REQUIRE(diag.items().empty());
  REQUIRE(ds.ok);
  REQUIRE(ds.frames.size() == 58);
  REQUIRE_FALSE(ds.monocular);
  OpenCvImageLoader L;
  ReplayCamera cam(ds, &L, diag);
  ReplayOdometry gt(ds, ReplayOdometry::Source::kGroundtruth);
  REQUIRE(cam.start() == 0);
  hal::RgbdFrame f;
  std::size_t n = 0, with_gt = 0;
  std::int64_t prev = -1;
  while (cam.read(f)) {
    ++n;
    REQUIRE(f.t_ns > prev);
    prev = f.t_ns;
    REQUIRE(f.colour.width == 640);
    REQUIRE(f.depth.width == 640);
    hal::OdometryMeasurement m;
    with_gt += gt.update(f, m) ? 1 : 0;
    // a real depth image: most of the centre row has valid depth in 0.3..10 m
    int valid = 0;
    for (int u = 0; u < 640; u += 8) {
      const double z = f.depth.at(u, 240);
      valid += (z > 0.3 && z < 10.0) ? 1 : 0;
    }
    REQUIRE(valid > 40);
  }
  REQUIRE(n == 58);
  REQUIRE(with_gt == 58);
  REQUIRE(diag.items().empty());
}
