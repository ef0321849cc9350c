// objslam_checkpoint (apps/checkpoint), the journal both objslam-live and
// objslam_ros write and resume from: what the programs' suites cannot see
// from outside. Every value must read back to the same bits (the resume's
// fingerprint depends on it), the markers and depth images the node adds
// must land on their frames, and a bad file must be named with its line.
#include <sys/stat.h>

#include <catch2/catch.hpp>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "io_test_util.hpp"
#include "objslam/apps/checkpoint.hpp"

using objslam::test_io::TempDir;
namespace ck = objslam::checkpoint;

namespace {

ck::JournalFrame frame(std::int64_t t_ns, double x) {
  ck::JournalFrame f;
  f.t_ns = t_ns;
  f.odom_valid = true;
  f.odom.t = objslam::Vec3(x, 1.0 / 3.0, -2e-17);
  f.odom.R(0, 1) = 0.1 + x;  // not a rotation: the journal keeps whatever doubles it was given
  objslam::Detection d;
  d.box << 1.25, 2.0 / 7.0, 30.5, 40.0;
  d.score = 0.123456789012345678;
  d.label.set("potted plant");
  f.detections.push_back(d);
  return f;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

bool exists(const std::string& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0;
}

}  // namespace

TEST_CASE("checkpoint journal: frames, accelerometer, finish markers and depth read back bit for bit") {
  TempDir dir;
  const std::string cdir = dir.file("checkpoint");
  ck::Journal j(cdir);
  // A depth view with padding at the end of each row: the journal packs the rows.
  std::vector<std::uint16_t> px = {1, 2, 3, 999, 4, 5, 6, 999};
  objslam::DepthView depth;
  depth.kind = objslam::DepthView::Kind::kRawU16;
  depth.data = px.data();
  depth.width = 3;
  depth.height = 2;
  depth.stride_bytes = 4 * sizeof(std::uint16_t);
  depth.metres_per_unit = 1.0 / 5000.0;

  ck::JournalFrame a = frame(1000, 0.7);
  a.accel_valid = true;
  a.accel = objslam::Vec3(0.1, -9.81, 1.0 / 9.0);
  j.add(a, &depth);
  j.add(frame(2000, 0.8));
  j.add_finish();  // after the second frame
  objslam::io::Diagnostics diag;
  REQUIRE(j.write_segment(diag));
  j.add_finish();  // a finish with no frame since the segment: opens the next one
  REQUIRE(j.write_segment(diag));
  j.add(frame(3000, 0.9));
  REQUIRE(j.write_segment(diag));
  ck::Manifest m;
  m.program = "objslam_ros";
  m.camera = "/camera/rgb/image_color";
  m.last_t_ns = 3000;
  m.depth = true;
  m.fingerprint = 0x0123456789abcdefull;
  m.K.fx = 525.5;
  m.K.width = 640;
  m.K.height = 480;
  m.counts = {{"frames_processed", 3}, {"signals", 1}};
  REQUIRE(j.commit(m, diag));
  CHECK(exists(cdir + "/depth-000001.bin"));
  CHECK_FALSE(exists(cdir + "/depth-000003.bin"));

  ck::Journal r(cdir);
  ck::Manifest back;
  back.program = "objslam_ros";
  std::vector<ck::JournalFrame> frames;
  std::vector<ck::DepthFrame> depths;
  REQUIRE(r.load(&back, &frames, diag, &depths));
  INFO(objslam::test_io::all_diags(diag));
  CHECK(back.segments == 3);
  CHECK(back.journal_frames == 3);
  CHECK(back.fingerprint == m.fingerprint);
  CHECK(back.camera == m.camera);
  CHECK(back.counts == m.counts);
  CHECK(back.K.width == 640);
  REQUIRE(frames.size() == 3);
  CHECK(frames[0].accel_valid);
  CHECK(same_bits(frames[0].accel.z(), 1.0 / 9.0));
  CHECK_FALSE(frames[1].accel_valid);
  CHECK_FALSE(frames[0].finish_after);
  CHECK(frames[1].finish_after);  // both markers belong to the second frame
  CHECK_FALSE(frames[2].finish_after);
  CHECK(same_bits(frames[2].odom.t.y(), 1.0 / 3.0));
  CHECK(same_bits(frames[2].odom.R(0, 1), 0.1 + 0.9));
  CHECK(same_bits(frames[2].detections[0].box(1), 2.0 / 7.0));
  CHECK(same_bits(frames[2].detections[0].score, 0.123456789012345678));
  CHECK(std::string(frames[2].detections[0].label.c_str()) == "potted plant");
  REQUIRE(depths.size() == 1);
  CHECK(depths[0].t_ns == 1000);
  const objslam::DepthView v = depths[0].view();
  CHECK(v.width == 3);
  CHECK(v.height == 2);
  CHECK(same_bits(v.metres_per_unit, 1.0 / 5000.0));
  CHECK(same_bits(v.at(2, 1), 6 * (1.0 / 5000.0)));  // row 1 packed after row 0's 3 pixels
  CHECK(same_bits(v.at(0, 1), 4 * (1.0 / 5000.0)));
  // The journal goes on after the loaded segments.
  r.add(frame(4000, 1.0));
  REQUIRE(r.write_segment(diag));
  CHECK(exists(cdir + "/" + ck::segment_name(4)));
}

TEST_CASE("checkpoint journal: a stale depth file is removed, bad lines and files are named") {
  TempDir dir;
  dir.mkdir("checkpoint");
  const std::string cdir = dir.file("checkpoint");
  dir.write("checkpoint/depth-000001.bin", "D 1000 2 1 1 0.001 2\nxx");  // of an earlier journal in this folder
  ck::Journal j(cdir);
  j.add(frame(1000, 0.5));
  objslam::io::Diagnostics diag;
  REQUIRE(j.write_segment(diag));
  CHECK_FALSE(exists(cdir + "/depth-000001.bin"));

  std::vector<ck::JournalFrame> frames;
  CHECK_FALSE(ck::parse_journal("a 1 2 3\n", "j.txt", &frames, diag));
  CHECK(objslam::test_io::has_diag(diag, "j.txt:1: error:", "accelerometer line"));
  diag.clear();
  frames.clear();
  const std::string f = "f 1 1 1 0 0 0 1 0 0 0 1 0 0 0 0\n";
  CHECK_FALSE(ck::parse_journal(f + "a 1 2\n", "j.txt", &frames, diag));
  CHECK(objslam::test_io::has_diag(diag, "j.txt:2: error:", "accelerometer line wants"));
  diag.clear();
  frames.clear();
  CHECK_FALSE(ck::parse_journal("F\n", "j.txt", &frames, diag));
  CHECK(objslam::test_io::has_diag(diag, "j.txt:1: error:", "finish line not after a frame"));

  ck::Manifest m;
  m.program = "objslam_ros";
  diag.clear();
  CHECK_FALSE(ck::parse_manifest("objslam-live checkpoint 1\n", "c.txt", &m, diag));
  CHECK(objslam::test_io::has_diag(diag, "c.txt:1: error:", "not an objslam_ros checkpoint"));

  // A depth segment cut short: the load fails, naming the file.
  ck::Journal k(cdir);
  k.add(frame(1000, 0.5));
  REQUIRE(k.write_segment(diag));
  ck::Manifest mm;
  mm.program = "objslam_ros";
  mm.camera = "/image";
  REQUIRE(k.commit(mm, diag));
  dir.write("checkpoint/depth-000001.bin", "D 1000 2 3 2 0.001 12\nshort");
  ck::Manifest back;
  back.program = "objslam_ros";
  std::vector<ck::DepthFrame> depths;
  frames.clear();
  diag.clear();
  CHECK_FALSE(k.load(&back, &frames, diag, &depths));
  INFO(objslam::test_io::all_diags(diag));
  CHECK(objslam::test_io::has_diag(diag, cdir + "/depth-000001.bin: error:", "the file ends"));
}
