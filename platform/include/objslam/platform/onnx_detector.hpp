#pragma once
// YOLOv8-style ONNX detector through cv::dnn, implementing hal::Detector.
//
// Model contract (documented for users, PLATFORM.md): one input, NCHW float
// RGB in [0, 1], size net_width x net_height; one output [1, 4 + nc, N]:
// for each of N candidates, cx, cy, w, h in network-input pixels, then nc
// class scores (already sigmoid-ed, no objectness) — the layout exported by
// `yolo export format=onnx` for v8 detection models. nc must equal the number
// of lines of the class-names file.
//
// Pipeline: letterbox (uniform scale to fit, centred, grey 114 padding) ->
// forward -> per candidate best class and score >= score_threshold ->
// boxes back to original image pixels (undo pad and scale, clipped to the
// image) -> per-class NMS (IoU > nms_iou suppressed, higher score first,
// ties by lower index) -> at most the list capacity, highest scores first
// (overflow counted).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "objslam/hal/hal.hpp"
#include "objslam/io/diag.hpp"

namespace objslam::platform {

/// Letterbox mapping: net = img * scale + pad.
struct Letterbox {
  double scale = 1, pad_x = 0, pad_y = 0;
  int new_w = 0, new_h = 0;  ///< resized image inside the network input
};
Letterbox letterbox_for(int img_w, int img_h, int net_w, int net_h);

struct ScoredBox {
  Box box = Box::Zero();  ///< x1, y1, x2, y2
  int cls = -1;
  float score = 0;
  int index = 0;  ///< candidate index (deterministic tie-break)
};

double iou(const Box& a, const Box& b);

/// Per-class NMS; returns survivors sorted by score (desc), then index.
std::vector<ScoredBox> nms_per_class(std::vector<ScoredBox> boxes, double iou_threshold);

struct YoloDecodeParams {
  float score_threshold = 0.25f;
  double nms_iou = 0.45;
};

/// Decodes a [1, channels, n] row-major output (channels = 4 + nc) into
/// image-coordinate boxes after NMS. Candidates with a non-finite value or
/// an empty box are skipped.
std::vector<ScoredBox> decode_yolov8(const float* data, int channels, int n, const Letterbox& lb, int img_w,
                                     int img_h, const YoloDecodeParams& p);

struct OnnxDetectorOptions {
  std::string model_path;    ///< .onnx
  std::string classes_path;  ///< one class name per line
  int net_width = 640, net_height = 640;
  YoloDecodeParams decode;
};

class OnnxDetector final : public hal::Detector {
 public:
  explicit OnnxDetector(OnnxDetectorOptions options);
  ~OnnxDetector() override;
  OnnxDetector(const OnnxDetector&) = delete;
  OnnxDetector& operator=(const OnnxDetector&) = delete;

  /// Loads the class names and the network; false with the problem in diag
  /// ("path[:line]: error: message": the class names file, the model).
  bool load(io::Diagnostics& diag);
  bool loaded() const;
  /// Why the last detect() failed (a forward pass, not an input file).
  const std::string& error() const { return error_; }
  const std::vector<std::string>& class_names() const { return names_; }

  bool detect(const hal::RgbdFrame& frame, hal::DetectionList& out) override;
  const char* name() const override { return "onnx-yolov8 (cv::dnn)"; }
  /// Detections dropped because the list was full (cumulative).
  std::uint64_t overflow() const { return overflow_; }

 private:
  OnnxDetectorOptions opt_;
  std::string error_;
  std::vector<std::string> names_;
  struct Impl;
  std::unique_ptr<Impl> impl_;  // owns the cv::dnn::Net
  std::uint64_t overflow_ = 0;
};

}  // namespace objslam::platform
