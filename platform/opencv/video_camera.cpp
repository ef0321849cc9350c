#include "objslam/platform/video_camera.hpp"

#include <time.h>

#include <cerrno>
#include <cmath>

#include <opencv2/videoio.hpp>

#include "objslam/hal/drop_detector.hpp"

namespace objslam::platform {

struct VideoCamera::Impl {
  VideoCameraOptions opt;
  cv::VideoCapture cap;
  cv::Mat frame;
  hal::DropDetector drops;
  std::uint64_t next_seq = 0;
  bool ended = false;
};

VideoCamera::VideoCamera(VideoCameraOptions options) : impl_(std::make_unique<Impl>()) {
  impl_->opt = std::move(options);
  label_ = impl_->opt.path.empty() ? "video:/dev/video" + std::to_string(impl_->opt.index) : "video:" + impl_->opt.path;
}
VideoCamera::~VideoCamera() = default;

int VideoCamera::start() {
  auto& m = *impl_;
  if (m.cap.isOpened()) return 0;
  bool ok = false;
  try {
    ok = m.opt.path.empty() ? m.cap.open(m.opt.index) : m.cap.open(m.opt.path);
  } catch (const cv::Exception&) {
    ok = false;
  }
  if (!ok || !m.cap.isOpened()) {
    error_ = m.opt.path.empty() ? "no camera at index " + std::to_string(m.opt.index)
                                : m.opt.path + ": cannot open video";
    return -ENODEV;
  }
  if (m.opt.path.empty()) {
    if (m.opt.width > 0) m.cap.set(cv::CAP_PROP_FRAME_WIDTH, m.opt.width);
    if (m.opt.height > 0) m.cap.set(cv::CAP_PROP_FRAME_HEIGHT, m.opt.height);
  }
  const double fps = m.cap.get(cv::CAP_PROP_FPS);
  m.drops.configure(fps > 0 && std::isfinite(fps) ? static_cast<std::int64_t>(1e9 / fps) : 0);
  m.next_seq = 0;
  m.ended = false;
  error_.clear();
  return 0;
}

void VideoCamera::stop() { impl_->cap.release(); }
bool VideoCamera::at_end() const { return impl_->ended; }

bool VideoCamera::read(hal::RgbdFrame& f) {
  auto& m = *impl_;
  if (!m.cap.isOpened()) return false;
  if (!m.cap.read(m.frame) || m.frame.empty()) {
    m.ended = !m.opt.path.empty();  // a file has ended; a device may only stall
    return false;
  }
  if (m.frame.type() != CV_8UC3) return false;
  std::int64_t t_ns;
  if (m.opt.path.empty()) {
    timespec ts{};
    ::clock_gettime(CLOCK_MONOTONIC, &ts);
    t_ns = static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
  } else {
    t_ns = static_cast<std::int64_t>(std::llround(m.cap.get(cv::CAP_PROP_POS_MSEC) * 1e6));
  }
  f.t_ns = t_ns;
  f.sequence = m.next_seq++;
  m.drops.observe(f.sequence, t_ns);
  f.colour.format = hal::ColourView::Format::kBGR8;
  f.colour.data = m.frame.data;
  f.colour.width = m.frame.cols;
  f.colour.height = m.frame.rows;
  f.colour.stride_bytes = m.frame.step;
  f.depth = DepthView{};
  f.intrinsics = m.opt.intrinsics;
  f.intrinsics.width = m.frame.cols;
  f.intrinsics.height = m.frame.rows;
  return true;
}

hal::CameraStats VideoCamera::stats() const {
  hal::CameraStats s;
  impl_->drops.fill(s);
  return s;
}

}  // namespace objslam::platform
