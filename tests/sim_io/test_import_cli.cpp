// `objslam import` front end: arguments, output file, strict mode, exit codes.
#include <catch2/catch.hpp>

#include "io_test_util.hpp"
#include "objslam/apps/commands.hpp"
#include "objslam/io/detections.hpp"
#include "objslam/sim/importers.hpp"
#include "test_support.hpp"

using namespace objslam::sim;
using objslam::test_io::TempDir;

namespace {
int run(std::vector<std::string> args) {
  args.insert(args.begin(), "import");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  return objslam::apps::run_import_command(static_cast<int>(argv.size()), argv.data());
}
}  // namespace

TEST_CASE("import yolo with --image-size and --names writes detections.csv") {
  TempDir t;
  t.mkdir("labels");
  t.write("labels/1.5.txt", "0 0.5 0.5 0.5 0.5 0.8\n1 0.25 0.25 0.5 0.5\n");
  t.write("labels/2.5.txt", "0 0.5 0.5 0.5 0.5 0.8\n9 0.5 0.5 0.5 0.5 0.8\n");  // line 2: bad class
  t.write("names.txt", "cup\ntv\n");
  const std::string out = t.file("detections.csv");
  REQUIRE(run({"yolo", t.file("labels"), "-o", out, "--names", t.file("names.txt"), "--image-size", "200x100"}) == 0);
  Diagnostics d;
  std::vector<DetectionRow> rows;
  REQUIRE(read_detections_csv(out, {}, rows, d));
  REQUIRE(rows.size() == 3);
  REQUIRE(rows[0].label == "cup");
  REQUIRE(rows[0].box == objslam::Box(50, 25, 150, 75));
  REQUIRE(rows[1].label == "tv");
  REQUIRE(rows[1].score == 1.0);
  REQUIRE(rows[2].t_ns == 2500000000LL);
  // --strict: the bad class line makes it fail and leaves the old output
  const std::string before = t.read("detections.csv");
  REQUIRE(run({"yolo", t.file("labels"), "-o", out, "--names", t.file("names.txt"), "--camera", "fr1", "--strict"}) ==
          1);
  REQUIRE(t.read("detections.csv") == before);
  // --min-score drops the 0.8 boxes
  REQUIRE(run({"yolo", t.file("labels"), "-o", out, "--names", t.file("names.txt"), "--image-size", "200x100",
               "--min-score", "0.9"}) == 0);
  rows.clear();
  REQUIRE(read_detections_csv(out, {}, rows, d));
  REQUIRE(rows.size() == 1);
}

TEST_CASE("import usage errors return 2") {
  REQUIRE(run({}) == 2);
  REQUIRE(run({"bogus", "x"}) == 2);
  REQUIRE(run({"yolo", "x", "--image-size", "640"}) == 2);
  REQUIRE(run({"yolo", "x", "--frobnicate"}) == 2);
  REQUIRE(run({"yolo", "x", "--min-score"}) == 2);
  REQUIRE(run({"ellipsoid", "/nonexistent/dir"}) == 1);
}

TEST_CASE("shared data: import ellipsoid and oaslam from the command line") {
  OBJSLAM_REQUIRE_SHARED();
  TempDir t;
  const std::string data = objslam::test::shared_dir() + "/data";
  REQUIRE(run({"ellipsoid", data + "/tum_fr3_cabinet/bbox", "-o", t.file("a.csv"), "--camera", "fr3"}) == 0);
  REQUIRE(run({"oaslam", data + "/tum_fr2_desk/detections_yolov5_oaslam.json", "-o", t.file("b.csv")}) == 0);
  Diagnostics d;
  std::vector<DetectionRow> a, b;
  REQUIRE(read_detections_csv(t.file("a.csv"), {}, a, d));
  REQUIRE(read_detections_csv(t.file("b.csv"), {}, b, d));
  REQUIRE(d.items().empty());
  REQUIRE(a.size() == 51);
  REQUIRE(b.size() == 34331);
}
