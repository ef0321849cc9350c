// TUM RGB-D bags (sim/rosbag.hpp): a bag written from a synthetic folder
// replays to the folder's map bit for bit; the /tf chain composes; bad bags
// (truncated, corrupted, missing topics, wrong types, stamps out of order)
// are errors naming the bag and the message, never a crash.
#include <rosbag/bag.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <tf2_msgs/TFMessage.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "io_test_util.hpp"
#include "objslam/io/detections.hpp"
#include "objslam/sim/camera.hpp"
#include "objslam/sim/image_io.hpp"
#include "objslam/sim/importers.hpp"
#include "objslam/sim/rosbag.hpp"
#include "objslam/sim/runner.hpp"
#include "objslam/sim/synth.hpp"

namespace {

namespace sim = objslam::sim;
namespace sy = objslam::sim::synth;
using objslam::Pose;
using objslam::Vec3;
using objslam::io::Diagnostics;
using objslam::test_io::all_diags;
using objslam::test_io::has_diag;
using objslam::test_io::TempDir;

/// Same bits (so -0.0 != 0.0 and a NaN equals itself): "bit-identical".
bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
bool same_bits(const Pose& a, const Pose& b) {
  for (int i = 0; i < 9; ++i)
    if (!same_bits(a.R.data()[i], b.R.data()[i])) return false;
  for (int i = 0; i < 3; ++i)
    if (!same_bits(a.t[i], b.t[i])) return false;
  return true;
}

/// The synthetic `tiny` scene as a folder under dir/ds and as dir/ds.bag.
void synth_folder_and_bag(const TempDir& dir, std::uint64_t seed, int frames) {
  sy::SceneSpec spec;
  REQUIRE(sy::named_scene("tiny", &spec));
  std::string err;
  REQUIRE(sy::apply_setting(&spec, "frames", std::to_string(frames), &err));
  sy::Scene sc;
  Diagnostics diag;
  REQUIRE(sy::build_scene(spec, seed, &sc, diag));
  REQUIRE(sy::write_dataset(sc, dir.file("ds"), sy::WriteOptions{}, diag));
  sim::OpenCvImageLoader loader;
  INFO(all_diags(diag));
  REQUIRE(sim::write_tum_bag(dir.file("ds"), dir.file("ds.bag"), loader, diag));
}

ros::Time at(double s) { return ros::Time(s); }

sensor_msgs::Image rgb_image(double t, int w = 4, int h = 3) {
  sensor_msgs::Image im;
  im.header.stamp = at(t);
  im.header.frame_id = "/cam";
  im.width = static_cast<std::uint32_t>(w);
  im.height = static_cast<std::uint32_t>(h);
  im.encoding = "rgb8";
  im.step = im.width * 3;
  im.data.assign(im.step * im.height, 7);
  return im;
}

sensor_msgs::CameraInfo info(double t, int w = 4, int h = 3) {
  sensor_msgs::CameraInfo ci;
  ci.header.stamp = at(t);
  ci.width = static_cast<std::uint32_t>(w);
  ci.height = static_cast<std::uint32_t>(h);
  ci.K = {2, 0, 1.5, 0, 2, 1, 0, 0, 1};
  return ci;
}

tf2_msgs::TFMessage tf_world_cam(double t, double x) {
  geometry_msgs::TransformStamped tr;
  tr.header.stamp = at(t);
  tr.header.frame_id = "/world";
  tr.child_frame_id = "/cam";
  tr.transform.translation.x = x;
  tr.transform.rotation.w = 1;
  tf2_msgs::TFMessage m;
  m.transforms.push_back(tr);
  return m;
}

/// A small valid bag: 3 rgb frames with camera_info and /tf; `defect`
/// changes one thing about it.
enum class Defect { kNone, kNoRgb, kNoCameraInfo, kRgbOutOfOrder, kImuWrongType, kNoTf, kDuplicateStamp };
void write_small_bag(const std::string& path, Defect defect) {
  rosbag::Bag bag;
  bag.open(path, rosbag::bagmode::Write);
  const double t[3] = {10.0, 10.1, defect == Defect::kRgbOutOfOrder ? 10.05 : 10.2};
  for (int i = 0; i < 3; ++i) {
    const double ti = defect == Defect::kDuplicateStamp && i == 2 ? t[1] : t[i];
    if (defect != Defect::kNoRgb) bag.write("/camera/rgb/image_color", at(10.0 + 0.1 * i), rgb_image(ti));
    if (defect != Defect::kNoCameraInfo) bag.write("/camera/rgb/camera_info", at(10.0 + 0.1 * i), info(ti));
    if (defect != Defect::kNoTf) bag.write("/tf", at(10.0 + 0.1 * i), tf_world_cam(10.0 + 0.1 * i, i));
  }
  if (defect == Defect::kImuWrongType) bag.write("/imu", at(10.0), rgb_image(10.0));
  bag.close();
}

std::vector<char> read_bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::vector<char>((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}
void write_bytes(const std::string& path, const std::vector<char>& b, std::size_t n) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(b.data(), static_cast<std::streamsize>(n));
}

/// Opens the bag and decodes every frame's images, as a run would.
bool open_and_decode(const std::string& path, const sim::BagReadOptions& o, Diagnostics& diag) {
  sim::BagDataset bag;
  if (!bag.open(path, o, diag)) return false;
  sim::ColourImage c;
  sim::DepthImage d;
  std::string err;
  for (const auto& f : bag.dataset().frames) {
    bag.images().load_colour(f.rgb, c, err);
    if (!f.depth.empty()) bag.images().load_depth(f.depth, d, err);
  }
  return true;
}

/// First `n` entries of a TUM list file (comments dropped).
std::string first_entries(const std::string& path, int n) {
  std::ifstream f(path);
  std::string line, out;
  while (n > 0 && std::getline(f, line)) {
    if (line.empty() || line[0] == '#') continue;
    out += line + "\n";
    --n;
  }
  return out;
}

/// Two runs' maps and trajectories equal bit for bit.
void check_same_run(const sim::RunResult& a, const sim::RunResult& b) {
  REQUIRE(b.map.size() == a.map.size());
  for (std::size_t i = 0; i < a.map.size(); ++i) {
    const auto &x = a.map[i], &y = b.map[i];
    CHECK(x.id == y.id);
    CHECK(x.label == y.label);
    CHECK(x.observations == y.observations);
    for (int k = 0; k < 3; ++k) {
      CHECK(same_bits(x.c[k], y.c[k]));
      CHECK(same_bits(x.a[k], y.a[k]));
    }
    CHECK(same_bits(x.q.w(), y.q.w()));
    CHECK(same_bits(x.q.x(), y.q.x()));
    CHECK(same_bits(x.q.y(), y.q.y()));
    CHECK(same_bits(x.q.z(), y.q.z()));
  }
  REQUIRE(b.trajectory.size() == a.trajectory.size());
  for (std::size_t i = 0; i < a.trajectory.size(); ++i) {
    CHECK(b.trajectory[i].t_ns == a.trajectory[i].t_ns);
    CHECK(same_bits(b.trajectory[i].T_w_c, a.trajectory[i].T_w_c));
  }
}

}  // namespace

TEST_CASE("a TUM-like bag and the same sequence as a folder give bit-identical runs") {
  TempDir dir;
  synth_folder_and_bag(dir, 7, 30);

  sim::RunOptions opt;
  opt.odometry = sim::OdometryInput::kGroundTruth;
  opt.quiet = true;
  opt.checkpoint_frames = 0;
  Diagnostics fdiag, bdiag;
  sim::RunResult folder, bagged;
  sim::OpenCvImageLoader loader;
  REQUIRE(sim::run_dataset(dir.file("ds"), dir.file("out_folder"), opt, &loader, nullptr, fdiag, &folder));

  sim::BagReadOptions bo;
  bo.detections = dir.file("ds/detections.csv");
  bo.require_groundtruth = true;
  sim::BagDataset bag;
  INFO(all_diags(bdiag));
  REQUIRE(bag.open(dir.file("ds.bag"), bo, bdiag));
  CHECK(bdiag.items().empty());

  // The same frames: stamps, depth association, ground truth (bits), detections.
  sim::LoadOptions lo;
  Diagnostics ldiag;
  const sim::Dataset ds = sim::load_dataset(dir.file("ds"), lo, ldiag);
  const sim::Dataset& bs = bag.dataset();
  REQUIRE(ds.frames.size() == 30);
  REQUIRE(bs.frames.size() == ds.frames.size());
  CHECK(bs.monocular == ds.monocular);
  CHECK(bs.camera.K.fx == ds.camera.K.fx);
  CHECK(bs.camera.K.cy == ds.camera.K.cy);
  CHECK(bs.camera.depth_scale == ds.camera.depth_scale);
  REQUIRE(bs.groundtruth.size() == ds.groundtruth.size());
  for (std::size_t i = 0; i < ds.groundtruth.size(); ++i) {
    CHECK(bs.groundtruth[i].t_ns == ds.groundtruth[i].t_ns);
    CHECK(same_bits(bs.groundtruth[i].pose, ds.groundtruth[i].pose));
  }
  REQUIRE(bs.accelerometer.size() == ds.accelerometer.size());
  for (std::size_t i = 0; i < ds.accelerometer.size(); ++i) CHECK(bs.accelerometer[i].v == ds.accelerometer[i].v);
  std::size_t depth_frames = 0;
  for (std::size_t i = 0; i < ds.frames.size(); ++i) {
    const auto &a = ds.frames[i], &b = bs.frames[i];
    CHECK(a.t_ns == b.t_ns);
    CHECK(a.depth.empty() == b.depth.empty());
    CHECK(a.has_groundtruth == b.has_groundtruth);
    CHECK(same_bits(a.groundtruth, b.groundtruth));
    CHECK(a.detections.size() == b.detections.size());
    if (a.depth.empty()) continue;
    // Depth through 32FC1 metres back to the folder's 16-bit units exactly.
    sim::DepthImage da, db;
    std::string err;
    REQUIRE(loader.load_depth(a.depth, da, err));
    REQUIRE(bag.images().load_depth(b.depth, db, err));
    CHECK(da.data == db.data);
    ++depth_frames;
  }
  CHECK(depth_frames == ds.frames.size());

  sim::RunBackends backends;
  backends.images = &bag.images();
  REQUIRE(sim::run_loaded(bs, dir.file("ds.bag"), dir.file("out_bag"), opt, backends, bdiag, &bagged));
  REQUIRE(folder.map.size() >= 2);  // a map worth comparing
  check_same_run(folder, bagged);
  // And so the written files too.
  CHECK(dir.read("out_bag/map.csv") == dir.read("out_folder/map.csv"));
  CHECK(dir.read("out_bag/trajectory.txt") == dir.read("out_folder/trajectory.txt"));
}

TEST_CASE("shared data: the real fr3_cabinet frames as a bag replay to the folder's map bit for bit") {
  OBJSLAM_REQUIRE_SHARED();
  // Its first 20 frames (real JPEG colour, 16-bit PNG depth, the 100 Hz
  // motion-capture ground truth at other stamps than the images) in a folder
  // beside the data, with the fr3 camera and the sequence's boxes as detections.csv.
  const std::string data = objslam::test::shared_dir() + "/data/tum_fr3_cabinet";
  TempDir t;
  t.mkdir("cab");
  REQUIRE(::symlink((data + "/rgb").c_str(), t.file("cab/rgb").c_str()) == 0);
  REQUIRE(::symlink((data + "/depth").c_str(), t.file("cab/depth").c_str()) == 0);
  REQUIRE(::symlink((data + "/groundtruth.txt").c_str(), t.file("cab/groundtruth.txt").c_str()) == 0);
  t.write("cab/rgb.txt", first_entries(data + "/rgb.txt", 20));
  t.write("cab/depth.txt", first_entries(data + "/depth.txt", 20));
  sim::CameraModel cam;
  REQUIRE(sim::camera_preset("fr3", cam));
  t.write("cab/camera.csv", sim::camera_csv_text(cam));
  Diagnostics diag;
  sim::ImportOptions io;
  io.image_width = 640;
  io.image_height = 480;
  std::vector<objslam::io::DetectionRow> dets;
  REQUIRE(sim::import_ellipsoid(data + "/bbox", io, dets, diag));
  REQUIRE(objslam::io::write_detections_csv(t.file("cab/detections.csv"), dets, diag));

  sim::OpenCvImageLoader loader;
  INFO(all_diags(diag));
  REQUIRE(sim::write_tum_bag(t.file("cab"), t.file("cab.bag"), loader, diag));
  sim::RunOptions opt;
  opt.odometry = sim::OdometryInput::kGroundTruth;
  opt.quiet = true;
  opt.checkpoint_frames = 0;
  sim::RunResult folder, bagged;
  Diagnostics fdiag, bdiag;
  REQUIRE(sim::run_dataset(t.file("cab"), t.file("out_folder"), opt, &loader, nullptr, fdiag, &folder));
  sim::BagReadOptions bo;
  bo.detections = t.file("cab/detections.csv");
  bo.require_groundtruth = true;
  sim::BagDataset bag;
  REQUIRE(bag.open(t.file("cab.bag"), bo, bdiag));
  REQUIRE(bag.dataset().frames.size() == 20);
  sim::RunBackends backends;
  backends.images = &bag.images();
  REQUIRE(sim::run_loaded(bag.dataset(), t.file("cab.bag"), t.file("out_bag"), opt, backends, bdiag, &bagged));
  CHECK(folder.trajectory.size() == 20);
  CHECK(folder.map.size() >= 1);  // the cabinet
  check_same_run(folder, bagged);
}

TEST_CASE("32FC1 depth in metres reads back as every 16-bit depth value it was written from") {
  // A folder with one 256x256 frame holding each raw value 0..65535 once.
  TempDir dir;
  dir.mkdir("f/rgb");
  dir.mkdir("f/depth");
  dir.write("f/camera.csv", "fx,fy,cx,cy,width,height,depth_scale\n200,200,127.5,127.5,256,256,5000\n");
  dir.write("f/rgb.txt", "1.000000 rgb/0.ppm\n");
  dir.write("f/depth.txt", "1.000000 depth/0.pgm\n");
  {
    std::string ppm = "P6\n256 256\n255\n" + std::string(256 * 256 * 3, '\x40');
    dir.write("f/rgb/0.ppm", ppm);
    std::string pgm = "P5\n256 256\n65535\n";
    for (int v = 0; v < 65536; ++v) {
      pgm += static_cast<char>(v >> 8);  // 16-bit PGM is big-endian
      pgm += static_cast<char>(v & 0xff);
    }
    dir.write("f/depth/0.pgm", pgm);
  }
  sim::PnmImageLoader pnm;
  Diagnostics diag;
  INFO(all_diags(diag));
  REQUIRE(sim::write_tum_bag(dir.file("f"), dir.file("f.bag"), pnm, diag));
  sim::BagDataset bag;
  REQUIRE(bag.open(dir.file("f.bag"), sim::BagReadOptions{}, diag));
  REQUIRE(bag.dataset().frames.size() == 1);
  sim::DepthImage d;
  std::string err;
  REQUIRE(bag.images().load_depth(bag.dataset().frames[0].depth, d, err));
  REQUIRE(d.data.size() == 65536);
  std::size_t wrong = 0;
  for (std::size_t v = 0; v < d.data.size(); ++v) wrong += d.data[v] != v;
  CHECK(wrong == 0);
  // No /tf in this folder: no ground truth, said as a warning.
  CHECK(bag.dataset().groundtruth.empty());
  CHECK(has_diag(diag, dir.file("f.bag") + ": warning: no /tf transform to frame 'openni_rgb_optical_frame'"));
}

TEST_CASE("the /tf chain from the world composes every link, statics at their latest stamp") {
  // world -(motion capture)-> base -(static, published late)-> mount -(static)-> camera.
  // base: at t=1 s x=1, rotated 90 deg about z; at t=2 s x=5. mount: 1 up
  // the base's y; camera: 2 along the mount's z, rotated 90 deg about x.
  const double s = std::sqrt(0.5);
  std::vector<sim::TfSample> tf;
  tf.push_back({1'000'000'000, "world", "base", {1, 0, 0, 0, 0, s, s}, 1});
  tf.push_back({1'500'000'000, "base", "mount", {0, 1, 0, 0, 0, 0, 1}, 2});
  tf.push_back({1'500'000'000, "mount", "camera", {0, 0, 2, s, 0, 0, s}, 2});
  tf.push_back({2'000'000'000, "world", "base", {5, 0, 0, 0, 0, s, s}, 3});
  tf.push_back({2'500'000'000, "mount", "camera", {0, 0, 3, s, 0, 0, s}, 4});  // after t=2 s: not used
  Diagnostics diag;
  std::vector<objslam::io::TimedPose> out;
  REQUIRE(sim::compose_tf_chain(tf, "world", "camera", "x.bag", out, diag));
  REQUIRE(out.size() == 2);  // one per motion-capture sample
  CHECK(out[0].t_ns == 1'000'000'000);
  // Camera origin = t_base + Rz90 (t_mount + t_camera) = (1,0,0) + Rz90 (0,1,2) = (0,0,2);
  // its z axis = Rz90 Rx90 e_z = Rz90 (0,-1,0) = (1,0,0).
  CHECK((out[0].pose.t - Vec3(0, 0, 2)).norm() < 1e-12);
  CHECK((out[0].pose.R * Vec3::UnitZ() - Vec3(1, 0, 0)).norm() < 1e-12);
  CHECK((out[1].pose.t - Vec3(4, 0, 2)).norm() < 1e-12);

  // A frame with no transform to it, a cycle, and a stamp going back are errors.
  Diagnostics d2;
  CHECK_FALSE(sim::compose_tf_chain(tf, "world", "lens", "x.bag", out, d2));
  CHECK(has_diag(d2, "x.bag: error: no /tf transform to frame 'lens'"));
  std::vector<sim::TfSample> cyc{{1, "a", "b", {0, 0, 0, 0, 0, 0, 1}, 1}, {1, "b", "a", {0, 0, 0, 0, 0, 0, 1}, 1}};
  Diagnostics d3;
  CHECK_FALSE(sim::compose_tf_chain(cyc, "world", "b", "x.bag", out, d3));
  CHECK(has_diag(d3, "x.bag: error: /tf has a cycle"));
  std::vector<sim::TfSample> back = tf;
  back.push_back({1'200'000'000, "world", "base", {1, 0, 0, 0, 0, 0, 1}, 5});
  Diagnostics d4;
  CHECK_FALSE(sim::compose_tf_chain(back, "world", "camera", "x.bag", out, d4));
  CHECK(has_diag(d4, "x.bag: error: /tf message 5 (t=1.200000)", "earlier than the previous one"));
}

TEST_CASE("a bag without the needed topics, with wrong types or stamps out of order is an error naming it") {
  TempDir dir;
  struct Case {
    Defect defect;
    bool require_gt;
    const char* diag;  // expected text after "BAG: error: "
  };
  const Case cases[] = {
      {Defect::kNoRgb, false, "no messages on /camera/rgb/image_color (topics in the bag: /camera/rgb/camera_info"},
      {Defect::kNoCameraInfo, false, "no usable /camera/rgb/camera_info message"},
      {Defect::kRgbOutOfOrder, false, "/camera/rgb/image_color message 3 (t=10.050000): stamp earlier than"},
      {Defect::kDuplicateStamp, false, "/camera/rgb/image_color message 3 (t=10.100000): stamp equal to"},
      {Defect::kImuWrongType, false, "topic /imu has type sensor_msgs/Image"},
      {Defect::kNoTf, true, "no /tf transform to frame 'cam'"},
  };
  int k = 0;
  for (const auto& c : cases) {
    const std::string path = dir.file("bad" + std::to_string(k++) + ".bag");
    write_small_bag(path, c.defect);
    sim::BagReadOptions o;
    o.require_groundtruth = c.require_gt;
    Diagnostics diag;
    sim::BagDataset bag;
    INFO(c.diag << "\n" << all_diags(diag));
    CHECK_FALSE(bag.open(path, o, diag));
    CHECK(has_diag(diag, path + ": error: " + c.diag));
  }
  // The valid one opens, with the /tf ground truth at each frame; without a
  // /tf and not required, only a warning.
  {
    const std::string path = dir.file("good.bag");
    write_small_bag(path, Defect::kNone);
    sim::BagReadOptions o;
    o.require_groundtruth = true;
    Diagnostics diag;
    sim::BagDataset bag;
    INFO(all_diags(diag));
    REQUIRE(bag.open(path, o, diag));
    REQUIRE(bag.dataset().frames.size() == 3);
    CHECK(bag.dataset().frames[2].has_groundtruth);
    CHECK(bag.dataset().frames[2].groundtruth.t.x() == 2.0);
    CHECK(bag.dataset().monocular);
    CHECK(has_diag(diag, path + ": warning: no messages on /camera/depth/image"));
    sim::ColourImage im;
    std::string err;
    REQUIRE(bag.images().load_colour(bag.dataset().frames[0].rgb, im, err));
    CHECK(im.width == 4);
    CHECK(im.data == std::vector<std::uint8_t>(4 * 3 * 3, 7));
  }
  {
    const std::string path = dir.file("notf.bag");
    write_small_bag(path, Defect::kNoTf);
    Diagnostics diag;
    sim::BagDataset bag;
    CHECK(bag.open(path, sim::BagReadOptions{}, diag));
    CHECK(has_diag(diag, path + ": warning: no /tf transform to frame 'cam'", "no ground truth"));
  }
}

TEST_CASE("bag images: mono8, bgr8, 16UC1 millimetres in either byte order; other encodings are refused") {
  TempDir dir;
  const std::string path = dir.file("enc.bag");
  {
    rosbag::Bag bag;
    bag.open(path, rosbag::bagmode::Write);
    const char* colour_enc[3] = {"mono8", "bgr8", "yuv422"};
    const char* depth_enc[3] = {"16UC1", "16UC1", "8UC1"};
    const std::uint16_t mm[4] = {0, 1000, 13107, 13108};  // 13107 mm is the last that fits 5000 units per metre
    for (int i = 0; i < 3; ++i) {
      const double t = 10.0 + 0.1 * i;
      sensor_msgs::Image c = rgb_image(t, 4, 1);
      c.encoding = colour_enc[i];
      if (i == 0) c.step = 4, c.data.assign(4, 9);
      bag.write("/camera/rgb/image_color", at(t), c);
      bag.write("/camera/rgb/camera_info", at(t), info(t, 4, 1));
      sensor_msgs::Image d = rgb_image(t, 4, 1);
      d.encoding = depth_enc[i];
      d.step = 8;
      d.is_bigendian = i == 1;
      d.data.resize(8);
      for (int k = 0; k < 4; ++k) {
        const std::uint8_t lo = static_cast<std::uint8_t>(mm[k] & 0xff), hi = static_cast<std::uint8_t>(mm[k] >> 8);
        d.data[2 * k] = d.is_bigendian ? hi : lo;
        d.data[2 * k + 1] = d.is_bigendian ? lo : hi;
      }
      bag.write("/camera/depth/image", at(t), d);
    }
    bag.close();
  }
  Diagnostics diag;
  sim::BagDataset bag;
  INFO(all_diags(diag));
  REQUIRE(bag.open(path, sim::BagReadOptions{}, diag));
  const auto& fr = bag.dataset().frames;
  REQUIRE(fr.size() == 3);
  sim::ColourImage c;
  sim::DepthImage d;
  std::string err;
  const std::vector<std::uint16_t> units{0, 5000, 65535, 0};
  REQUIRE(bag.images().load_colour(fr[0].rgb, c, err));
  CHECK(c.format == objslam::hal::ColourView::Format::kGray8);
  CHECK(c.data == std::vector<std::uint8_t>(4, 9));
  REQUIRE(bag.images().load_depth(fr[0].depth, d, err));
  CHECK(d.data == units);
  REQUIRE(bag.images().load_colour(fr[1].rgb, c, err));
  CHECK(c.format == objslam::hal::ColourView::Format::kBGR8);
  REQUIRE(bag.images().load_depth(fr[1].depth, d, err));  // big-endian
  CHECK(d.data == units);
  CHECK_FALSE(bag.images().load_colour(fr[2].rgb, c, err));
  CHECK(err == "colour encoding 'yuv422' not supported (rgb8, bgr8, mono8)");
  CHECK_FALSE(bag.images().load_depth(fr[2].depth, d, err));
  CHECK(err.find("depth encoding '8UC1' not supported") == 0);
  CHECK_FALSE(bag.images().load_colour("enc.bag:/camera/rgb/image_color#4", c, err));
}

TEST_CASE("a truncated, corrupted or non-bag file is an error, never a crash") {
  TempDir dir;
  synth_folder_and_bag(dir, 3, 6);
  const std::vector<char> bytes = read_bytes(dir.file("ds.bag"));
  REQUIRE(bytes.size() > 10000);
  const std::string cut = dir.file("cut.bag");

  // Empty, text, and the bag cut at 12 places (the index is at the end, so
  // every cut loses it): each an error naming the file.
  std::vector<std::size_t> lengths{0, 13, 4096};
  for (int i = 1; i <= 8; ++i) lengths.push_back(bytes.size() * static_cast<std::size_t>(i) / 9);
  lengths.push_back(bytes.size() - 1);
  for (std::size_t n : lengths) {
    write_bytes(cut, bytes, n);
    Diagnostics diag;
    sim::BagDataset bag;
    INFO("cut at " << n << " of " << bytes.size() << "\n" << all_diags(diag));
    CHECK_FALSE(bag.open(cut, sim::BagReadOptions{}, diag));
    CHECK(has_diag(diag, cut + ": error: "));
  }
  dir.write("text.bag", "this is not a bag\n");
  {
    Diagnostics diag;
    sim::BagDataset bag;
    CHECK_FALSE(bag.open(dir.file("text.bag"), sim::BagReadOptions{}, diag));
    CHECK(has_diag(diag, dir.file("text.bag") + ": error: cannot read as a ROS 1 bag"));
  }
  {
    Diagnostics diag;
    sim::BagDataset bag;
    CHECK_FALSE(bag.open(dir.file("missing.bag"), sim::BagReadOptions{}, diag));
    CHECK(has_diag(diag, dir.file("missing.bag") + ": error: "));
  }

  // Bytes flipped at seeded random places: open and decode everything; what
  // is damaged must come back as diagnostics (reaching the end is the check).
  std::mt19937 rng(16);
  std::size_t failed = 0;
  const int copies = 40;
  for (int c = 0; c < copies; ++c) {
    std::vector<char> b = bytes;
    for (int k = 0; k < 8; ++k) b[std::uniform_int_distribution<std::size_t>(0, b.size() - 1)(rng)] ^= 0x5a;
    write_bytes(cut, b, b.size());
    Diagnostics diag;
    const bool ok = open_and_decode(cut, sim::BagReadOptions{}, diag);
    if (!ok) {
      CHECK(diag.errors() > 0);
      ++failed;
    }
  }
  // Most flips land in pixels (harmless); some must hit the records.
  CHECK(failed > 0);
}
