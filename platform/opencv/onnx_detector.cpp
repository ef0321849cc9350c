#include "objslam/platform/onnx_detector.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>

#include <opencv2/dnn.hpp>
#include <opencv2/imgproc.hpp>

namespace objslam::platform {

Letterbox letterbox_for(int img_w, int img_h, int net_w, int net_h) {
  Letterbox lb;
  if (img_w <= 0 || img_h <= 0 || net_w <= 0 || net_h <= 0) return lb;
  lb.scale = std::min(static_cast<double>(net_w) / img_w, static_cast<double>(net_h) / img_h);
  lb.new_w = std::max(1, static_cast<int>(std::lround(img_w * lb.scale)));
  lb.new_h = std::max(1, static_cast<int>(std::lround(img_h * lb.scale)));
  lb.pad_x = static_cast<double>((net_w - lb.new_w) / 2);
  lb.pad_y = static_cast<double>((net_h - lb.new_h) / 2);
  return lb;
}

double iou(const Box& a, const Box& b) {
  const double iw = std::min(a(2), b(2)) - std::max(a(0), b(0));
  const double ih = std::min(a(3), b(3)) - std::max(a(1), b(1));
  if (iw <= 0 || ih <= 0) return 0.0;
  const double inter = iw * ih;
  const double uni = (a(2) - a(0)) * (a(3) - a(1)) + (b(2) - b(0)) * (b(3) - b(1)) - inter;
  return uni > 0 ? inter / uni : 0.0;
}

std::vector<ScoredBox> nms_per_class(std::vector<ScoredBox> boxes, double iou_threshold) {
  std::sort(boxes.begin(), boxes.end(), [](const ScoredBox& a, const ScoredBox& b) {
    if (a.score != b.score) return a.score > b.score;
    return a.index < b.index;
  });
  std::vector<ScoredBox> keep;
  std::vector<char> dead(boxes.size(), 0);
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    if (dead[i]) continue;
    keep.push_back(boxes[i]);
    for (std::size_t j = i + 1; j < boxes.size(); ++j)
      if (!dead[j] && boxes[j].cls == boxes[i].cls && iou(boxes[i].box, boxes[j].box) > iou_threshold) dead[j] = 1;
  }
  return keep;
}

std::vector<ScoredBox> decode_yolov8(const float* data, int channels, int n, const Letterbox& lb, int img_w,
                                     int img_h, const YoloDecodeParams& p) {
  std::vector<ScoredBox> cands;
  if (!data || channels < 5 || n <= 0 || lb.scale <= 0) return cands;
  const int nc = channels - 4;
  auto at = [&](int c, int i) { return data[static_cast<std::size_t>(c) * static_cast<std::size_t>(n) + static_cast<std::size_t>(i)]; };
  for (int i = 0; i < n; ++i) {
    int best = -1;
    float best_s = 0;
    for (int c = 0; c < nc; ++c) {
      const float s = at(4 + c, i);
      if (std::isfinite(s) && (best < 0 || s > best_s)) {
        best = c;
        best_s = s;
      }
    }
    if (best < 0 || !(best_s >= p.score_threshold)) continue;
    const double cx = static_cast<double>(at(0, i)), cy = static_cast<double>(at(1, i));
    const double w = static_cast<double>(at(2, i)), h = static_cast<double>(at(3, i));
    if (!std::isfinite(cx) || !std::isfinite(cy) || !std::isfinite(w) || !std::isfinite(h) || w <= 0 || h <= 0)
      continue;
    auto ux = [&](double x) { return std::clamp((x - lb.pad_x) / lb.scale, 0.0, static_cast<double>(img_w)); };
    auto uy = [&](double y) { return std::clamp((y - lb.pad_y) / lb.scale, 0.0, static_cast<double>(img_h)); };
    ScoredBox b;
    b.box = Box(ux(cx - w / 2), uy(cy - h / 2), ux(cx + w / 2), uy(cy + h / 2));
    if (b.box(2) - b.box(0) <= 0 || b.box(3) - b.box(1) <= 0) continue;
    b.cls = best;
    b.score = best_s;
    b.index = i;
    cands.push_back(b);
  }
  return nms_per_class(std::move(cands), p.nms_iou);
}

struct OnnxDetector::Impl {
  cv::dnn::Net net;
  cv::Mat blob, letterboxed;
};

OnnxDetector::OnnxDetector(OnnxDetectorOptions options) : opt_(std::move(options)) {}
OnnxDetector::~OnnxDetector() = default;
bool OnnxDetector::loaded() const { return impl_ != nullptr; }

bool OnnxDetector::load(io::Diagnostics& diag) {
  impl_.reset();
  names_.clear();
  std::ifstream in(opt_.classes_path);
  if (!in) {
    diag.error(opt_.classes_path, 0, "cannot open class names file");
    return false;
  }
  std::string line;
  long n = 0;
  while (std::getline(in, line)) {
    ++n;
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
    if (line.empty()) {
      diag.error(opt_.classes_path, n, "empty class name");
      return false;
    }
    names_.push_back(line);
  }
  if (names_.empty()) {
    diag.error(opt_.classes_path, 0, "no class names");
    return false;
  }
  if (opt_.net_width <= 0 || opt_.net_height <= 0) {
    diag.error(opt_.model_path, 0, "network input size must be positive");
    return false;
  }
  auto impl = std::make_unique<Impl>();
  try {
    impl->net = cv::dnn::readNetFromONNX(opt_.model_path);
  } catch (const cv::Exception& e) {
    diag.error(opt_.model_path, 0, std::string("cannot load ONNX model: ") + e.what());
    return false;
  }
  if (impl->net.empty()) {
    diag.error(opt_.model_path, 0, "empty network");
    return false;
  }
  impl->net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  impl->net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  impl_ = std::move(impl);
  error_.clear();
  return true;
}

bool OnnxDetector::detect(const hal::RgbdFrame& frame, hal::DetectionList& out) {
  out.clear();
  const hal::ColourView& v = frame.colour;
  if (!impl_ || !v.valid()) return false;
  using F = hal::ColourView::Format;
  void* data = const_cast<std::uint8_t*>(v.data);
  cv::Mat rgb;
  if (v.format == F::kGray8) {
    cv::cvtColor(cv::Mat(v.height, v.width, CV_8UC1, data, v.stride_bytes), rgb, cv::COLOR_GRAY2RGB);
  } else if (v.format == F::kBGR8) {
    cv::cvtColor(cv::Mat(v.height, v.width, CV_8UC3, data, v.stride_bytes), rgb, cv::COLOR_BGR2RGB);
  } else {
    rgb = cv::Mat(v.height, v.width, CV_8UC3, data, v.stride_bytes);
  }
  const Letterbox lb = letterbox_for(v.width, v.height, opt_.net_width, opt_.net_height);
  impl_->letterboxed.create(opt_.net_height, opt_.net_width, CV_8UC3);
  impl_->letterboxed.setTo(cv::Scalar(114, 114, 114));
  cv::Mat roi = impl_->letterboxed(cv::Rect(static_cast<int>(lb.pad_x), static_cast<int>(lb.pad_y), lb.new_w, lb.new_h));
  cv::resize(rgb, roi, roi.size(), 0, 0, cv::INTER_LINEAR);
  cv::dnn::blobFromImage(impl_->letterboxed, impl_->blob, 1.0 / 255.0, cv::Size(), cv::Scalar(), false, false, CV_32F);
  cv::Mat result;
  try {
    impl_->net.setInput(impl_->blob);
    result = impl_->net.forward();
  } catch (const cv::Exception& e) {
    error_ = std::string("forward failed: ") + e.what();
    return false;
  }
  if (result.dims != 3 || result.size[0] != 1 || result.size[1] != 4 + static_cast<int>(names_.size()) ||
      result.type() != CV_32F) {
    error_ = "model output is not [1, 4+" + std::to_string(names_.size()) + ", N] float";
    return false;
  }
  if (!result.isContinuous()) result = result.clone();
  const auto boxes = decode_yolov8(result.ptr<float>(), result.size[1], result.size[2], lb, v.width, v.height,
                                   opt_.decode);
  for (const auto& b : boxes) {
    Detection d;
    d.box = b.box;
    d.label.set(names_[static_cast<std::size_t>(b.cls)].c_str());
    d.score = static_cast<double>(b.score);
    if (!out.push_back(d)) ++overflow_;
  }
  return true;
}

}  // namespace objslam::platform
