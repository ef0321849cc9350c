// Replay backend in lockstep over a PGM dataset (no OpenCV): every frame in
// order with the dataset's clock, bad images reported and skipped, odometry,
// IMU and detections served per frame.
#include <catch2/catch.hpp>

#include "io_test_util.hpp"
#include "objslam/sim/pgm.hpp"
#include "objslam/sim/replay.hpp"

using namespace objslam;
using namespace objslam::sim;
using objslam::test_io::all_diags;
using objslam::test_io::has_diag;
using objslam::test_io::TempDir;

namespace {
void make_dataset(const TempDir& t) {
  const int w = 8, h = 6;
  t.write("camera.csv", "fx,fy,cx,cy,width,height,depth_scale\n10,10,4,3,8,6,1000\n");
  t.mkdir("rgb");
  t.mkdir("depth");
  std::vector<std::uint8_t> grey(w * h, 128);
  std::vector<std::uint16_t> depth(w * h, 2000);  // 2 m
  Diagnostics wd;
  for (int k = 0; k < 5; ++k) {
    grey[0] = static_cast<std::uint8_t>(k);
    write_pnm8(t.file("rgb/" + std::to_string(k) + ".pgm"), w, h, 1, grey.data(), wd);
    write_pgm16(t.file("depth/" + std::to_string(k) + ".pgm"), w, h, depth.data(), wd);
  }
  // frame 2: depth of the wrong size; frame 3: corrupt colour
  write_pgm16(t.file("depth/2.pgm"), w + 1, h, std::vector<std::uint16_t>((w + 1) * h, 1).data(), wd);
  REQUIRE(wd.ok());
  t.write("rgb/3.pgm", "P5\n8 6\n255\n\x01\x02");
  t.write("rgb.txt", "0.0 rgb/0.pgm\n0.1 rgb/1.pgm\n0.2 rgb/2.pgm\n0.3 rgb/3.pgm\n0.4 rgb/4.pgm\n0.5 rgb/missing.pgm\n");
  t.write("depth.txt", "0.0 depth/0.pgm\n0.1 depth/1.pgm\n0.2 depth/2.pgm\n0.3 depth/3.pgm\n0.4 depth/4.pgm\n");
  t.write("groundtruth.txt", "0.0 0 0 0 0 0 0 1\n0.1 0.1 0 0 0 0 0 1\n0.4 0.4 0 0 0 0 0 1\n");
  t.write("odometry.txt", "0.1 5 0 0 0 0 0 1\n");
  t.write("accelerometer.txt", "0.05 0 9.8 0\n0.35 0 9.7 0.1\n");
  std::string det = "timestamp,label,score,xmin,ymin,xmax,ymax\n";
  for (int k = 0; k < 70; ++k) det += "0.4,cup,0.5,1,1,3,3\n";  // more than the list holds
  det += "0.1,chair,0.9,1,1,5,5\n";
  t.write("detections.csv", det);
}
}  // namespace

TEST_CASE("replay: lockstep frames, skipped bad images, dataset clock") {
  TempDir t;
  make_dataset(t);
  Diagnostics d;
  Dataset ds = load_dataset(t.path, {}, d);
  INFO(all_diags(d));
  REQUIRE(ds.frames.size() == 6);
  PnmImageLoader loader;
  ReplayCamera cam(ds, &loader, d);
  hal::RgbdFrame f;
  REQUIRE_FALSE(cam.read(f));  // not started
  REQUIRE(cam.start() == 0);
  std::vector<std::int64_t> times;
  std::vector<std::uint64_t> seq;
  REQUIRE_FALSE(cam.at_end());
  while (cam.read(f)) {
    times.push_back(f.t_ns);
    seq.push_back(f.sequence);
    REQUIRE(f.colour.valid());
    REQUIRE(f.colour.format == hal::ColourView::Format::kGray8);
    REQUIRE(f.colour.data[0] == f.sequence);  // the right image for the frame
    REQUIRE(f.depth.valid());
    REQUIRE(f.depth.at(2, 2) == Approx(2.0).epsilon(1e-12));
    REQUIRE(f.intrinsics.fx == 10);
    REQUIRE(cam.current()->t_ns == f.t_ns);
  }
  REQUIRE(times == std::vector<std::int64_t>{0, 100000000, 400000000});
  REQUIRE(seq == std::vector<std::uint64_t>{0, 1, 4});
  REQUIRE(cam.at_end());  // frame 5 was the last, skipped: the end all the same
  REQUIRE(cam.stats().delivered == 3);
  REQUIRE(cam.stats().dropped_sequence == 3);
  REQUIRE(cam.stats().dropped_timestamp == 1);  // 0.1 -> 0.4 s with a 0.1 s period
  REQUIRE(cam.skipped() == 3);
  REQUIRE(has_diag(d, t.file("depth/2.pgm") + ": warning: depth image is 9x6, camera expects 8x6; frame 2 skipped"));
  REQUIRE(has_diag(d, t.file("rgb/3.pgm") + ": warning: truncated raster"));
  REQUIRE(has_diag(d, t.file("rgb/missing.pgm") + ": warning: cannot open; frame 5 skipped"));
  REQUIRE(cam.current() == nullptr);
}

TEST_CASE("replay: odometry, IMU and detector per frame") {
  TempDir t;
  make_dataset(t);
  Diagnostics d;
  Dataset ds = load_dataset(t.path, {}, d);
  hal::RgbdFrame f;
  f.t_ns = 100000000;
  ReplayOdometry gt(ds, ReplayOdometry::Source::kGroundtruth), odo(ds, ReplayOdometry::Source::kOdometry);
  hal::OdometryMeasurement m;
  REQUIRE(gt.update(f, m));
  REQUIRE(m.valid);
  REQUIRE(m.kind == hal::OdometryMeasurement::Kind::kAbsolute);
  REQUIRE(m.pose.t.x() == 0.1);
  REQUIRE(m.t_ns == f.t_ns);
  REQUIRE(odo.update(f, m));
  REQUIRE(m.pose.t.x() == 5.0);
  f.t_ns = 200000000;
  REQUIRE_FALSE(gt.update(f, m));  // no ground truth within 20 ms
  REQUIRE_FALSE(m.valid);
  f.t_ns = 123;  // not a frame
  REQUIRE_FALSE(odo.update(f, m));

  ReplayImu imu(ds);
  hal::ImuSample s;
  REQUIRE_FALSE(imu.read(0, s));
  REQUIRE(imu.read(350000000, s));
  REQUIRE(s.t_ns == 350000000);
  REQUIRE(s.accel.z() == 0.1);
  REQUIRE(imu.read(300000000, s));
  REQUIRE(s.accel.y() == 9.8);

  ReplayDetector det(ds);
  hal::DetectionList list;
  f.t_ns = 100000000;
  REQUIRE(det.detect(f, list));
  REQUIRE(list.size() == 1);
  REQUIRE(std::string(list[0].label.c_str()) == "chair");
  REQUIRE(list[0].box == Box(1, 1, 5, 5));
  f.t_ns = 400000000;
  REQUIRE(det.detect(f, list));
  REQUIRE(list.size() == cap::kMaxDetections);
  REQUIRE(det.refused() == 70 - cap::kMaxDetections);
  f.t_ns = 0;
  REQUIRE(det.detect(f, list));
  REQUIRE(list.empty());
}

TEST_CASE("replay: detections-only dataset needs no loader") {
  TempDir t;
  t.write("detections.csv", "timestamp,label,score,xmin,ymin,xmax,ymax\n1.0,cup,0.9,1,1,10,10\n2.0,cup,0.9,1,1,10,10\n");
  Diagnostics d;
  LoadOptions o;
  o.camera = "fr3";
  Dataset ds = load_dataset(t.path, o, d);
  ReplayCamera cam(ds, nullptr, d);
  REQUIRE(cam.start() == 0);
  hal::RgbdFrame f;
  int n = 0;
  while (cam.read(f)) {
    REQUIRE_FALSE(f.colour.valid());
    REQUIRE_FALSE(f.depth.valid());
    REQUIRE(f.intrinsics.width == 640);
    ++n;
  }
  REQUIRE(n == 2);
}
