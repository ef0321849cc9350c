// YOLOv8 decoding + NMS on synthetic output tensors, letterbox mapping, and
// the cv::dnn loading path end to end on fixtures/models/tiny_yolov8.onnx
// (made by tools/make_tiny_onnx.py; its constant anchors are listed there).
#include <catch2/catch.hpp>

#include <vector>

#include "objslam/platform/onnx_detector.hpp"
#include "test_support.hpp"

using namespace objslam;
using namespace objslam::platform;

namespace {
// [1, 4+nc, n] tensor builder.
struct Tensor {
  int c, n;
  std::vector<float> v;
  Tensor(int nc, int n_) : c(4 + nc), n(n_), v(static_cast<std::size_t>(c * n_), 0.f) {}
  void set(int i, float cx, float cy, float w, float h, int cls, float s) {
    float* d = v.data();
    d[0 * n + i] = cx;
    d[1 * n + i] = cy;
    d[2 * n + i] = w;
    d[3 * n + i] = h;
    d[(4 + cls) * n + i] = s;
  }
};
}  // namespace

TEST_CASE("letterbox: scale, centring and the inverse mapping") {
  const Letterbox lb = letterbox_for(640, 480, 640, 640);
  REQUIRE(lb.scale == Approx(1.0));
  REQUIRE(lb.new_w == 640);
  REQUIRE(lb.new_h == 480);
  REQUIRE(lb.pad_x == 0);
  REQUIRE(lb.pad_y == 80);
  const Letterbox lb2 = letterbox_for(1280, 480, 640, 640);
  REQUIRE(lb2.scale == Approx(0.5));
  REQUIRE(lb2.new_h == 240);
  REQUIRE(lb2.pad_y == 200);
}

TEST_CASE("decode: boxes back to image pixels, threshold, per-class NMS") {
  Tensor t(3, 6);
  // Network 640x640 for a 1280x480 image: scale 0.5, pad_y 200.
  t.set(0, 320, 320, 100, 50, 2, 0.9f);   // image: cx 640, cy 240, w 200, h 100
  t.set(1, 322, 321, 100, 50, 2, 0.6f);   // overlaps 0, same class -> suppressed
  t.set(2, 322, 321, 100, 50, 1, 0.5f);   // same place, other class -> kept
  t.set(3, 100, 250, 40, 40, 0, 0.2f);    // below threshold 0.25
  t.set(4, 5, 210, 20, 20, 0, 0.3f);      // crosses the left edge: clipped at x = 0
  // 5: all zero -> no class reaches the threshold
  const Letterbox lb = letterbox_for(1280, 480, 640, 640);
  YoloDecodeParams p;
  const auto out = decode_yolov8(t.v.data(), t.c, t.n, lb, 1280, 480, p);
  REQUIRE(out.size() == 3);
  REQUIRE(out[0].index == 0);
  REQUIRE(out[0].cls == 2);
  REQUIRE(out[0].box(0) == Approx(540));
  REQUIRE(out[0].box(1) == Approx(190));
  REQUIRE(out[0].box(2) == Approx(740));
  REQUIRE(out[0].box(3) == Approx(290));
  REQUIRE(out[1].index == 2);
  REQUIRE(out[1].cls == 1);
  REQUIRE(out[2].index == 4);
  REQUIRE(out[2].box(0) == Approx(0.0));
  REQUIRE(out[2].box(2) == Approx(30.0));  // (5+10-0)/0.5
  REQUIRE(out[2].box(1) == Approx(0.0));   // (210-10-200)/0.5
  // A stricter NMS keeps more, a looser one as many here; threshold moves too.
  p.nms_iou = 0.99;
  REQUIRE(decode_yolov8(t.v.data(), t.c, t.n, lb, 1280, 480, p).size() == 4);
  p.score_threshold = 0.1f;
  REQUIRE(decode_yolov8(t.v.data(), t.c, t.n, lb, 1280, 480, p).size() == 5);
}

TEST_CASE("nms: IoU and ordering") {
  REQUIRE(iou(Box(0, 0, 10, 10), Box(5, 0, 15, 10)) == Approx(50.0 / 150.0));
  REQUIRE(iou(Box(0, 0, 10, 10), Box(10, 0, 20, 10)) == 0.0);
  std::vector<ScoredBox> b(3);
  b[0] = {Box(0, 0, 10, 10), 0, 0.5f, 0};
  b[1] = {Box(1, 0, 11, 10), 0, 0.8f, 1};  // IoU with 0 = 0.818
  b[2] = {Box(50, 50, 60, 60), 0, 0.8f, 2};
  const auto k = nms_per_class(b, 0.5);
  REQUIRE(k.size() == 2);
  REQUIRE(k[0].index == 1);  // equal scores: lower index first
  REQUIRE(k[1].index == 2);
}

TEST_CASE("onnx detector: load errors name the file") {
  OnnxDetectorOptions o;
  o.model_path = "fixtures/models/does_not_exist.onnx";
  o.classes_path = "fixtures/models/tiny_yolov8.names";
  OnnxDetector d(o);
  objslam::io::Diagnostics diag;
  REQUIRE_FALSE(d.load(diag));
  REQUIRE(diag.items().size() == 1);
  REQUIRE(diag.items()[0].str().rfind("fixtures/models/does_not_exist.onnx: error: cannot load ONNX model", 0) == 0);
  o.classes_path = "fixtures/models/nope.names";
  OnnxDetector d2(o);
  objslam::io::Diagnostics diag2;
  REQUIRE_FALSE(d2.load(diag2));
  REQUIRE(diag2.items().size() == 1);
  REQUIRE(diag2.items()[0].str() == "fixtures/models/nope.names: error: cannot open class names file");
}

TEST_CASE("onnx detector: cv::dnn loads the tiny model and runs end to end") {
  OnnxDetectorOptions o;
  o.model_path = objslam::test::source_dir() + "/fixtures/models/tiny_yolov8.onnx";
  o.classes_path = objslam::test::source_dir() + "/fixtures/models/tiny_yolov8.names";
  o.net_width = 64;
  o.net_height = 64;
  OnnxDetector det(o);
  objslam::io::Diagnostics load_diag;
  REQUIRE(det.load(load_diag));
  REQUIRE(det.class_names().size() == 2);
  // A 128x96 BGR image with a padded stride: scale 0.5, pad_y 8.
  const int w = 128, h = 96;
  const std::size_t stride = 3 * w + 16;
  std::vector<std::uint8_t> img(stride * h, 77);
  hal::RgbdFrame f;
  f.colour = {hal::ColourView::Format::kBGR8, img.data(), w, h, stride};
  hal::DetectionList out;
  REQUIRE(det.detect(f, out));
  REQUIRE(out.size() == 2);
  // Anchor 0: (32,32,20,10) class 1 "bottle" 0.9 -> image (44, 38, 84, 58).
  REQUIRE(std::string(out[0].label.c_str()) == "bottle");
  REQUIRE(out[0].score == Approx(0.9).epsilon(1e-5));
  REQUIRE(out[0].box(0) == Approx(44));
  REQUIRE(out[0].box(1) == Approx(38));
  REQUIRE(out[0].box(2) == Approx(84));
  REQUIRE(out[0].box(3) == Approx(58));
  // Anchor 2: same box, class 0 "cup" 0.7, kept by per-class NMS.
  REQUIRE(std::string(out[1].label.c_str()) == "cup");
  REQUIRE(out[1].score == Approx(0.7).epsilon(1e-5));
  REQUIRE((out[1].box - out[0].box).norm() < 1e-9);
  REQUIRE(det.overflow() == 0);
}

TEST_CASE("onnx detector: class count must match the model output") {
  const std::string tmp = "/tmp/objslam_platform_three.names";
  {
    std::FILE* f = std::fopen(tmp.c_str(), "w");
    REQUIRE(f);
    std::fputs("a\nb\nc\n", f);
    std::fclose(f);
  }
  OnnxDetectorOptions o;
  o.model_path = objslam::test::source_dir() + "/fixtures/models/tiny_yolov8.onnx";
  o.classes_path = tmp;
  o.net_width = 64;
  o.net_height = 64;
  OnnxDetector det(o);
  objslam::io::Diagnostics load_diag;
  REQUIRE(det.load(load_diag));
  std::vector<std::uint8_t> img(32 * 32 * 3, 0);
  hal::RgbdFrame f;
  f.colour = {hal::ColourView::Format::kRGB8, img.data(), 32, 32, 96};
  hal::DetectionList out;
  REQUIRE_FALSE(det.detect(f, out));
  REQUIRE(det.error().find("[1, 4+3, N]") != std::string::npos);
  std::remove(tmp.c_str());
}
