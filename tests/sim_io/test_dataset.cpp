// Dataset folders: detections.csv / objects.csv / camera.csv rows, frame
// assembly (rgb, depth, ground truth, detections), strict mode, 3RScan.
#include <catch2/catch.hpp>

#include "io_test_util.hpp"
#include "objslam/sim/dataset.hpp"

using namespace objslam;
using namespace objslam::sim;
using objslam::test_io::all_diags;
using objslam::test_io::has_diag;
using objslam::test_io::TempDir;

TEST_CASE("detections.csv: each malformed-row class gives file:line") {
  const std::string text =
      "timestamp,label,score,xmin,ymin,xmax,ymax,instance\n"  // 1
      "1.0,chair,0.9,10,20,110,220,3\n"                       // 2 ok
      "1.0,chair,0.9,10,20,110\n"                             // 3 count
      "1.0,chair,high,10,20,110,220,3\n"                      // 4 non-numeric
      "1.0,chair,0.9,nan,20,110,220,3\n"                      // 5 NaN
      "1.0,chair,0.9,10,20,inf,220,3\n"                       // 6 Inf
      "1.0,chair,0.9,-1,20,110,220,3\n"                       // 7 negative
      "1.0,chair,0.9,110,20,10,220,3\n"                       // 8 inverted
      "1.0,chair,1.5,10,20,110,220,3\n"                       // 9 score
      "1.0,unicorn,0.9,10,20,110,220,3\n"                     // 10 unknown label
      "0.5,\"dining table\",0.8,1,2,3,4,\n"                   // 11 out of order: kept
      "x,chair,0.9,10,20,110,220,3\n"                         // 12 bad timestamp
      "2.0,chair,0.9,10,20,110,220,1.5\n";                    // 13 instance not int
  DetectionReadOptions opt;
  opt.labels = {"chair", "dining table"};
  Diagnostics d;
  std::vector<DetectionRow> rows;
  REQUIRE(parse_detections_csv(text, "det.csv", opt, rows, d));
  INFO(all_diags(d));
  REQUIRE(rows.size() == 2);
  REQUIRE(rows[0].line == 2);
  REQUIRE(rows[0].instance == 3);
  REQUIRE(rows[0].box == Box(10, 20, 110, 220));
  REQUIRE(rows[1].label == "dining table");
  REQUIRE(rows[1].instance == -1);
  REQUIRE(has_diag(d, "det.csv:3: warning: expected 8 fields, got 6"));
  REQUIRE(has_diag(d, "det.csv:4: warning: column 'score': 'high' is not a finite number"));
  REQUIRE(has_diag(d, "det.csv:5: warning: column 'xmin': 'nan' is not a finite number"));
  REQUIRE(has_diag(d, "det.csv:6: warning: column 'xmax': 'inf' is not a finite number"));
  REQUIRE(has_diag(d, "det.csv:7: warning: negative box coordinate"));
  REQUIRE(has_diag(d, "det.csv:8: warning: inverted or empty box"));
  REQUIRE(has_diag(d, "det.csv:9: warning: score outside [0, 1]"));
  REQUIRE(has_diag(d, "det.csv:10: warning: unknown label 'unicorn'"));
  REQUIRE(has_diag(d, "det.csv:11: warning: timestamp 0.5 out of order", "row kept"));
  REQUIRE(has_diag(d, "det.csv:12: warning: column 'timestamp': 'x'"));
  REQUIRE(has_diag(d, "det.csv:13: warning: column 'instance': '1.5' is not an integer"));
  REQUIRE(d.warnings() == 11);
  REQUIRE(d.errors() == 0);
}

TEST_CASE("detections.csv: write then read gives the same rows") {
  std::vector<DetectionRow> rows(2);
  rows[0].t_ns = 1341841278842700000LL;
  rows[0].label = "tv, monitor";
  rows[0].score = 0.25;
  rows[0].box = Box(1.5, 2.25, 100.125, 200);
  rows[0].instance = 7;
  rows[1].t_ns = 1341841279000000000LL;
  rows[1].label = "cup";
  rows[1].score = 1;
  rows[1].box = Box(0, 0, 640, 480);
  TempDir tmp;
  Diagnostics wd;
  REQUIRE(write_detections_csv(tmp.file("d.csv"), rows, wd));
  Diagnostics d;
  std::vector<DetectionRow> back;
  REQUIRE(read_detections_csv(tmp.file("d.csv"), {}, back, d));
  REQUIRE(d.items().empty());
  REQUIRE(back.size() == 2);
  for (std::size_t i = 0; i < 2; ++i) {
    REQUIRE(back[i].t_ns == rows[i].t_ns);
    REQUIRE(back[i].label == rows[i].label);
    REQUIRE(back[i].score == rows[i].score);
    REQUIRE(back[i].box == rows[i].box);
    REQUIRE(back[i].instance == rows[i].instance);
  }
}

TEST_CASE("objects.csv rows and malformed rows") {
  const std::string text =
      "instance,label,cx,cy,cz,dx,dy,dz,qw,qx,qy,qz\n"
      "1,chair,1,2,3,0.5,0.6,0.9,2,0,0,0\n"   // quaternion normalised
      "2,table,1,2,3,0.5,-0.6,0.9,1,0,0,0\n"  // negative extent
      "3,table,1,2,3,0.5,0.6,0.9,0,0,0,0\n"   // zero quaternion
      "1,cup,0,0,0,1,1,1,1,0,0,0\n"           // repeated instance
      "x,cup,0,0,0,1,1,1,1,0,0,0\n";          // non-integer instance
  Diagnostics d;
  std::vector<ObjectRow> o;
  REQUIRE(parse_objects_csv(text, "obj.csv", o, d));
  REQUIRE(o.size() == 1);
  REQUIRE(o[0].q.w() == 1.0);
  REQUIRE(o[0].d == Vec3(0.5, 0.6, 0.9));
  REQUIRE(has_diag(d, "obj.csv:3: warning: extents dx, dy, dz must be positive"));
  REQUIRE(has_diag(d, "obj.csv:4: warning: zero quaternion"));
  REQUIRE(has_diag(d, "obj.csv:5: warning: instance 1 repeated (first at line 2)"));
  REQUIRE(has_diag(d, "obj.csv:6: warning: column 'instance': 'x' is not an integer"));
  const std::string back = objects_csv_text(o);
  Diagnostics d2;
  std::vector<ObjectRow> o2;
  REQUIRE(parse_objects_csv(back, "b.csv", o2, d2));
  REQUIRE(d2.items().empty());
  REQUIRE(o2.size() == 1);
  REQUIRE(o2[0].c == o[0].c);
}

TEST_CASE("camera.csv, presets and the resolution order") {
  Diagnostics d;
  CameraModel c;
  REQUIRE(parse_camera_csv("fx,fy,cx,cy,width,height,depth_scale\n500,501,320,240,640,480,1000\n", "cam.csv", c, d));
  REQUIRE(c.K.fx == 500);
  REQUIRE(c.K.fy == 501);
  REQUIRE(c.K.width == 640);
  REQUIRE(c.depth_scale == 1000);
  REQUIRE_FALSE(parse_camera_csv("fx,fy,cx,cy,width,height,depth_scale\n500,501,320,240,0,480,1000\n", "c2.csv", c, d));
  REQUIRE(has_diag(d, "c2.csv:2: error: fx, fy, width, height and depth_scale must be positive"));
  REQUIRE_FALSE(parse_camera_csv("fx,fy,cx,cy,width,height\n1,1,1,1,1,1\n", "c3.csv", c, d));
  REQUIRE(has_diag(d, "c3.csv:1: error: header lacks column(s) depth_scale"));
  REQUIRE(camera_preset("fr3", c));
  REQUIRE(c.K.fx == 535.4);
  REQUIRE(c.depth_scale == 5000);
  REQUIRE(camera_preset_from_folder("/data/rgbd_dataset_freiburg2_desk", c));
  REQUIRE(c.K.fx == 520.9);
  REQUIRE_FALSE(camera_preset_from_folder("/data/desk", c));

  TempDir tmp;
  Diagnostics e;
  REQUIRE_FALSE(resolve_camera(tmp.path, "", c, e));
  REQUIRE(has_diag(e, tmp.path + ": error: no camera"));
  tmp.write("camera.csv", camera_csv_text(CameraModel{Intrinsics{400, 400, 200, 150, 400, 300}, 1000, {}, ""}));
  Diagnostics f;
  REQUIRE(resolve_camera(tmp.path, "", c, f));
  REQUIRE(c.K.width == 400);
  REQUIRE(resolve_camera(tmp.path, "fr1", c, f));  // the option wins
  REQUIRE(c.K.fx == 517.3);
}

namespace {
void write_tum_folder(const TempDir& t) {
  t.write("camera.csv", "fx,fy,cx,cy,width,height,depth_scale\n525,525,319.5,239.5,640,480,5000\n");
  t.write("rgb.txt", "# rgb\n1.000000 rgb/1.png\n1.100000 rgb/2.png\n1.200000 rgb/3.png\n1.300000 rgb/4.png\n");
  // depth of frame 3 is 25 ms away: unmatched
  t.write("depth.txt", "1.005 depth/1.png\n1.095 depth/2.png\n1.225 depth/3.png\n1.300 depth/4.png\n");
  t.write("groundtruth.txt", "0.985 0 0 0 0 0 0 1\n1.01 1 0 0 0 0 0 1\n1.11 2 0 0 0 0 0 1\n");
  t.write("detections.csv",
          "timestamp,label,score,xmin,ymin,xmax,ymax\n"
          "1.0,chair,0.9,1,1,10,10\n"
          "1.019,cup,0.9,1,1,10,10\n"    // nearest frame 1.0 (19 ms)
          "1.15,cup,0.9,1,1,10,10\n"     // 50 ms from both: dropped
          "1.3,chair,0.9,1,1,10,10\n"
          "1.3,tv,0.5,2,2,20,20\n");
  t.write("accelerometer.txt", "1.0 0 9.8 0\n1.2 0 9.7 0\n");
  t.write("objects.csv", "instance,label,cx,cy,cz,dx,dy,dz,qw,qx,qy,qz\n0,chair,1,2,3,0.5,0.5,1,1,0,0,0\n");
}
}  // namespace

TEST_CASE("load_dataset: TUM folder assembly") {
  TempDir t;
  write_tum_folder(t);
  Diagnostics d;
  Dataset ds = load_dataset(t.path, {}, d);
  INFO(all_diags(d));
  REQUIRE(ds.ok);
  REQUIRE(ds.kind == Dataset::Kind::kTum);
  REQUIRE(ds.frames.size() == 4);
  REQUIRE_FALSE(ds.monocular);
  REQUIRE(ds.has_images);
  REQUIRE(ds.frames[0].rgb == t.path + "/rgb/1.png");
  REQUIRE(ds.frames[0].depth == t.path + "/depth/1.png");
  REQUIRE(ds.frames[2].depth.empty());
  REQUIRE(has_diag(d, t.path + "/rgb.txt:4: warning: frame 1.200000 has no depth image"));
  // ground truth: associate.py greedy: (1.01->1.0, 10 ms), (1.11->1.1, 10 ms);
  // 0.985 (15 ms from 1.0) is then unused: 1.0 is taken.
  REQUIRE(ds.frames[0].has_groundtruth);
  REQUIRE(ds.frames[0].groundtruth.t.x() == 1.0);
  REQUIRE(ds.frames[1].groundtruth.t.x() == 2.0);
  REQUIRE_FALSE(ds.frames[2].has_groundtruth);
  REQUIRE(ds.groundtruth.size() == 3);
  // detections by nearest frame within 20 ms
  REQUIRE(ds.frames[0].detections.size() == 2);
  REQUIRE(ds.frames[1].detections.empty());
  REQUIRE(ds.frames[3].detections.size() == 2);
  REQUIRE(ds.frames[3].detections[1].label == "tv");
  REQUIRE(ds.detections_read == 5);
  REQUIRE(ds.detections_unmatched == 1);
  REQUIRE(has_diag(d, t.path + "/detections.csv:4: warning: no frame within 0.020000 s"));
  REQUIRE(ds.accelerometer.size() == 2);
  REQUIRE(ds.objects.size() == 1);
  REQUIRE(ds.camera.K.fx == 525);
  REQUIRE(find_frame(ds, 1100000000LL) == &ds.frames[1]);
  REQUIRE(find_frame(ds, 1100000001LL) == nullptr);
  // strict: the two warnings become fatal, nothing read is lost
  Diagnostics s;
  LoadOptions strict;
  strict.strict = true;
  Dataset ds2 = load_dataset(t.path, strict, s);
  REQUIRE_FALSE(ds2.ok);
  REQUIRE(ds2.frames.size() == 4);
  REQUIRE(s.errors() == 0);
  REQUIRE(s.warnings() == 2);
}

TEST_CASE("load_dataset: no rgb.txt -> frames are detection timestamps; no depth.txt -> monocular") {
  TempDir t;
  t.write("detections.csv",
          "timestamp,label,score,xmin,ymin,xmax,ymax\n2.0,cup,0.9,1,1,10,10\n1.0,cup,0.9,1,1,10,10\n"
          "1.0,tv,0.9,1,1,10,10\n3.0,tv,0.9,1,1,10,10\n");
  Diagnostics d;
  LoadOptions o;
  o.camera = "fr2";
  Dataset ds = load_dataset(t.path, o, d);
  REQUIRE(ds.ok);  // the out-of-order row is a warning, not an error
  REQUIRE(ds.monocular);
  REQUIRE_FALSE(ds.has_images);
  REQUIRE(ds.frames.size() == 3);
  REQUIRE(ds.frames[0].t_ns == 1000000000LL);
  REQUIRE(ds.frames[0].detections.size() == 2);
  REQUIRE(ds.frames[1].detections.size() == 1);
  REQUIRE(ds.frames[0].rgb.empty());
  REQUIRE(ds.camera.K.fx == 520.9);
}

TEST_CASE("load_dataset: errors for missing folder, camera, detections, frames") {
  Diagnostics d;
  Dataset ds = load_dataset("/nonexistent/x", {}, d);
  REQUIRE_FALSE(ds.ok);
  REQUIRE(has_diag(d, "/nonexistent/x: error: not a folder"));
  TempDir t;
  t.write("camera.csv", "fx,fy,cx,cy,width,height,depth_scale\n525,525,319.5,239.5,640,480,5000\n");
  Diagnostics e;
  Dataset ds2 = load_dataset(t.path, {}, e);
  REQUIRE_FALSE(ds2.ok);
  REQUIRE(has_diag(e, t.path + "/detections.csv: error: missing"));
  REQUIRE(has_diag(e, t.path + ": error: no frames"));
}

TEST_CASE("3RScan _info.txt, poses and sequence folder") {
  const std::string info =
      "m_versionNumber = 4\nm_sensorName = StructureSensor\nm_colorWidth = 960\nm_colorHeight = 540\n"
      "m_depthWidth = 224\nm_depthHeight = 172\nm_depthShift = 1000\n"
      "m_calibrationColorIntrinsic = 877.5 0 479.75 0 0 877.5 269.75 0 0 0 1 0 0 0 0 1 \n"
      "m_calibrationColorExtrinsic = 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1\n"
      "m_calibrationDepthIntrinsic = 204.75 0 111.5 0 0 279.5 85.75 0 0 0 1 0 0 0 0 1\n"
      "m_frames.size = 2\n";
  Diagnostics d;
  CameraModel c;
  REQUIRE(parse_rscan_info(info, "_info.txt", c, d));
  REQUIRE(c.K.fx == 877.5);
  REQUIRE(c.K.cx == 479.75);
  REQUIRE(c.K.fy == 877.5);
  REQUIRE(c.K.cy == 269.75);
  REQUIRE(c.K.width == 960);
  REQUIRE(c.depth_scale == 1000);
  REQUIRE(c.depth_width() == 224);
  REQUIRE(c.depth_K.fy == 279.5);
  Diagnostics e;
  REQUIRE_FALSE(parse_rscan_info("m_colorWidth = 960\nm_colorHeight = x\n", "i.txt", c, e));
  REQUIRE(has_diag(e, "i.txt:2: error: m_colorHeight: expected 1 finite numbers"));

  TempDir t;
  t.write("_info.txt", info);
  t.write("frame-000000.color.jpg", "");
  t.write("frame-000001.color.jpg", "");
  t.write("frame-000000.depth.pgm", "");
  t.write("frame-000000.pose.txt", "0 -1 0 1\n1 0 0 2\n0 0 1 3\n0 0 0 1\n");
  t.write("frame-000001.pose.txt", "2 0 0 1\n0 1 0 2\n0 0 1 3\n0 0 0 1\n");  // not a rotation
  t.write("detections.csv", "timestamp,label,score,xmin,ymin,xmax,ymax\n0.1,chair,0.9,1,1,10,10\n");
  Diagnostics f;
  Dataset ds = load_dataset(t.path, {}, f);
  INFO(all_diags(f));
  REQUIRE(ds.kind == Dataset::Kind::k3RScan);
  REQUIRE(ds.frames.size() == 2);
  REQUIRE(ds.frames[1].t_ns == 100000000LL);
  REQUIRE(ds.frames[0].depth == t.path + "/frame-000000.depth.pgm");
  REQUIRE(ds.frames[1].depth.empty());
  REQUIRE(ds.frames[0].has_groundtruth);
  REQUIRE(ds.frames[0].groundtruth.t == Vec3(1, 2, 3));
  REQUIRE((ds.frames[0].groundtruth.R * Vec3::UnitX() - Vec3::UnitY()).norm() < 1e-12);
  REQUIRE_FALSE(ds.frames[1].has_groundtruth);
  REQUIRE(has_diag(f, t.path + "/frame-000001.pose.txt: warning: rotation part is not orthonormal"));
  REQUIRE(ds.frames[1].detections.size() == 1);
}
