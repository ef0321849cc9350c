// Detection importers on small inline examples and on the shared real data.
#include <catch2/catch.hpp>

#include <set>

#include "io_test_util.hpp"
#include "objslam/io/csv.hpp"
#include "objslam/sim/importers.hpp"
#include "test_support.hpp"

using namespace objslam;
using namespace objslam::sim;
using objslam::test_io::all_diags;
using objslam::test_io::has_diag;
using objslam::test_io::TempDir;

TEST_CASE("COCO-80 names in id order") {
  const auto& n = coco80_names();
  REQUIRE(n.size() == 80);
  REQUIRE(n[0] == "person");
  REQUIRE(n[28] == "suitcase");
  REQUIRE(n[56] == "chair");
  REQUIRE(n[62] == "tv");
  REQUIRE(n[79] == "toothbrush");
  REQUIRE(std::set<std::string>(n.begin(), n.end()).size() == 80);
}

TEST_CASE("YOLO txt: normalised centre/size to pixels, optional conf, errors") {
  ImportOptions o;
  o.image_width = 640;
  o.image_height = 480;
  o.class_names = {"chair", "table"};
  Diagnostics d;
  std::vector<DetectionRow> out;
  const std::string text =
      "0 0.5 0.5 0.25 0.5 0.9\n"  // 1
      "1 0.1 0.1 0.4 0.4\n"       // 2: no conf -> 1; clipped at 0
      "2 0.5 0.5 0.1 0.1 0.5\n"   // 3: class out of range
      "0 0.5 0.5 0.1\n"           // 4: count
      "0 0.5 nan 0.1 0.1 0.3\n";  // 5: NaN
  REQUIRE(parse_yolo_txt(text, "y/1.5.txt", 1500000000LL, o, out, d));
  INFO(all_diags(d));
  REQUIRE(out.size() == 2);
  REQUIRE(out[0].label == "chair");
  REQUIRE(out[0].box == Box(240, 120, 400, 360));
  REQUIRE(out[0].score == 0.9);
  REQUIRE(out[0].t_ns == 1500000000LL);
  REQUIRE(out[1].score == 1.0);
  REQUIRE(out[1].box[0] == 0.0);
  REQUIRE(out[1].box[2] == Approx(0.3 * 640).epsilon(1e-12));
  REQUIRE(has_diag(d, "y/1.5.txt:3: warning: class id 2 outside 0..1"));
  REQUIRE(has_diag(d, "y/1.5.txt:4: warning: expected 5 or 6 fields"));
  REQUIRE(has_diag(d, "y/1.5.txt:5: warning: field 3: 'nan' is not a finite number"));
  Diagnostics e;
  ImportOptions nosize;
  REQUIRE_FALSE(parse_yolo_txt(text, "y.txt", 0, nosize, out, e));
  REQUIRE(has_diag(e, "y.txt: error: YOLO boxes are normalised"));
}

TEST_CASE("YOLO folder with an rgb.txt stem map; class names file") {
  TempDir t;
  t.mkdir("labels");
  t.write("labels/img_0001.txt", "1 0.5 0.5 0.5 0.5 0.7\n");
  t.write("labels/img_0000.txt", "0 0.5 0.5 0.5 0.5 0.8\n");
  t.write("labels/notes.txt", "0 0.5 0.5 0.5 0.5 0.8\n");  // not in rgb.txt, not a timestamp
  t.write("rgb.txt", "10.0 rgb/img_0000.png\n10.5 rgb/img_0001.png\n");
  t.write("names.txt", "# classes\n0: cup\n1: 'tv'\n");
  Diagnostics d;
  ImportOptions o;
  REQUIRE(read_class_names(t.file("names.txt"), o.class_names, d));
  REQUIRE(o.class_names == std::vector<std::string>{"cup", "tv"});
  REQUIRE(stem_times_from_rgb_list(t.file("rgb.txt"), o.stem_times, d));
  o.image_width = 100;
  o.image_height = 100;
  std::vector<DetectionRow> out;
  REQUIRE(import_yolo(t.file("labels"), o, out, d));
  REQUIRE(out.size() == 2);
  REQUIRE(out[0].t_ns == 10000000000LL);
  REQUIRE(out[0].label == "cup");
  REQUIRE(out[1].label == "tv");
  REQUIRE(has_diag(d, t.file("labels/notes.txt") + ": warning: file name is not a timestamp"));
}

TEST_CASE("EAO-SLAM txt: class id or name, x y w h") {
  Diagnostics d;
  std::vector<DetectionRow> out;
  REQUIRE(parse_eao_txt("56 10 20 30 40 0.9\ntvmonitor 1 2 3 4 0.5\n62 1 2 -3 4 0.5\n62 1 2 3 4\n", "e.txt", 7, {},
                        out, d));
  REQUIRE(out.size() == 2);
  REQUIRE(out[0].label == "chair");
  REQUIRE(out[0].box == Box(10, 20, 40, 60));
  REQUIRE(out[1].label == "tvmonitor");
  REQUIRE(has_diag(d, "e.txt:3: warning: inverted or empty box"));
  REQUIRE(has_diag(d, "e.txt:4: warning: expected 6 fields"));
}

TEST_CASE("EllipsoidSLAM bbox txt: id x1 y1 x2 y2 class prob [instance]") {
  Diagnostics d;
  std::vector<DetectionRow> out;
  REQUIRE(parse_ellipsoid_txt("0 175 24 560 397 28 0.42 0\n1 5 6 7 8 56 0.5\n2 5 6 4 8 56 0.5 1\n3 5 6 7 8 99 0.5 1\n",
                              "b.txt", 9, {}, out, d));
  REQUIRE(out.size() == 2);
  REQUIRE(out[0].label == "suitcase");
  REQUIRE(out[0].box == Box(175, 24, 560, 397));
  REQUIRE(out[0].score == 0.42);
  REQUIRE(out[0].instance == 0);
  REQUIRE(out[1].instance == -1);
  REQUIRE(has_diag(d, "b.txt:3: warning: inverted or empty box"));
  REQUIRE(has_diag(d, "b.txt:4: warning: class id 99 outside 0..79"));
}

TEST_CASE("OA-SLAM JSON: frames, detections, malformed entries with lines") {
  const std::string text =
      "[\n"
      " {\"file_name\": \"1.5.png\", \"detections\": [\n"
      "   {\"category_id\": 56, \"detection_score\": 0.75, \"bbox\": [1, 2, 30, 40]},\n"
      "   {\"category_id\": 56.5, \"detection_score\": 0.75, \"bbox\": [1, 2, 30, 40]},\n"
      "   {\"category_id\": 62, \"detection_score\": 0.75, \"bbox\": [1, 2, 30]},\n"
      "   {\"category_id\": 62, \"detection_score\": 0.75, \"bbox\": [30, 2, 1, 40]}\n"
      " ]},\n"
      " {\"file_name\": \"frame.png\", \"detections\": []},\n"
      " {\"detections\": []},\n"
      " {\"file_name\": \"0.5.png\", \"detections\": [{\"category_id\": 0, \"detection_score\": 1, \"bbox\": [0, 0, 1, 1]}]}\n"
      "]\n";
  Diagnostics d;
  std::vector<DetectionRow> out;
  REQUIRE(parse_oaslam_json(text, "det.json", {}, out, d));
  INFO(all_diags(d));
  REQUIRE(out.size() == 2);
  REQUIRE(out[0].t_ns == 500000000LL);  // sorted by time
  REQUIRE(out[0].label == "person");
  REQUIRE(out[1].label == "chair");
  REQUIRE(out[1].box == Box(1, 2, 30, 40));
  REQUIRE(has_diag(d, "det.json:4: warning: frame 0 (1.5.png) detection 1: category_id outside 0..79"));
  REQUIRE(has_diag(d, "det.json:5: warning: frame 0 (1.5.png) detection 2: needs numeric"));
  REQUIRE(has_diag(d, "det.json:6: warning: frame 0 (1.5.png) detection 3: inverted or empty box"));
  REQUIRE(has_diag(d, "det.json:8: warning: frame 1: file_name 'frame.png' is not a timestamp"));
  REQUIRE(has_diag(d, "det.json:9: warning: frame 2: needs \"file_name\""));
  Diagnostics e;
  REQUIRE_FALSE(parse_oaslam_json("[\n{\"file_name\": \"1.png\",\n \"detections\": [}\n]", "bad.json", {}, out, e));
  REQUIRE(has_diag(e, "bad.json:3: error: malformed JSON"));
  Diagnostics f;
  REQUIRE_FALSE(parse_oaslam_json("{\"a\": 1}", "obj.json", {}, out, f));
  REQUIRE(has_diag(f, "obj.json:1: error: expected a JSON list of frames"));
}

TEST_CASE("JSON parser: values, escapes, errors") {
  JsonValue v;
  std::string err;
  REQUIRE(parse_json("{\"a\": [1, -2.5e1, true, false, null], \"s\": \"x\\u00e9\\n\\\"\"}", v, err));
  REQUIRE(v.get("a")->array.size() == 5);
  REQUIRE(v.get("a")->array[1].number == -25.0);
  REQUIRE(v.get("s")->string == "x\xc3\xa9\n\"");
  REQUIRE(v.get("zz") == nullptr);
  for (const char* bad : {"", "[1,]", "{\"a\" 1}", "[1] 2", "\"abc", "[nan]", "[1e999]", "[\"\\ud800\"]", "tru"}) {
    INFO(bad);
    REQUIRE_FALSE(parse_json(bad, v, err));
  }
  REQUIRE_FALSE(parse_json(std::string(1000, '['), v, err));
  REQUIRE(err.find("nesting") != std::string::npos);
}

TEST_CASE("shared data: OA-SLAM YOLOv5 JSON of fr2_desk imports 34,331 detections in 2965 frames") {
  OBJSLAM_REQUIRE_SHARED();
  const std::string path = objslam::test::shared_dir() + "/data/tum_fr2_desk/detections_yolov5_oaslam.json";
  Diagnostics d;
  std::vector<DetectionRow> out;
  REQUIRE(import_oaslam(path, {}, out, d));
  INFO(all_diags(d));
  REQUIRE(d.items().empty());
  REQUIRE(out.size() == 34331);
  std::set<std::int64_t> frames;
  for (const auto& r : out) frames.insert(r.t_ns);
  REQUIRE(frames.size() == 2965);
  REQUIRE(out.front().t_ns == 1311868164363181000LL);
  // round trip through detections.csv keeps every row
  TempDir t;
  Diagnostics wd;
  REQUIRE(write_detections_csv(t.file("detections.csv"), out, wd));
  std::vector<DetectionRow> back;
  Diagnostics e;
  REQUIRE(read_detections_csv(t.file("detections.csv"), {}, back, e));
  REQUIRE(e.items().empty());
  REQUIRE(back.size() == out.size());
}

TEST_CASE("shared data: EllipsoidSLAM bbox folder of fr3_cabinet") {
  OBJSLAM_REQUIRE_SHARED();
  const std::string dir = objslam::test::shared_dir() + "/data/tum_fr3_cabinet/bbox";
  // expected counts from the files themselves: one detection per non-blank line
  std::size_t lines = 0;
  const auto files = list_files(dir, ".txt");
  for (const auto& f : files) {
    std::string text;
    Diagnostics dd;
    REQUIRE(read_text_file(join_path(dir, f), text, dd));
    for (const auto& l : split_lines(text)) lines += !is_blank_or_comment(l.text);
  }
  REQUIRE(files.size() == 58);
  Diagnostics d;
  std::vector<DetectionRow> out;
  REQUIRE(import_ellipsoid(dir, {}, out, d));
  INFO(all_diags(d));
  REQUIRE(d.items().empty());
  REQUIRE(out.size() == lines);
  REQUIRE(out.size() == 51);
  std::set<std::int64_t> frames;
  for (const auto& r : out) frames.insert(r.t_ns);
  REQUIRE(out.front().t_ns == 1341841278842700000LL);
  REQUIRE(out.front().label == "suitcase");
}
