#pragma once
// hal::Camera over cv::VideoCapture: a webcam by index or a video file.
// Colour only (BGR8 frames). Timestamps: for a file, the container's
// position (CAP_PROP_POS_MSEC) so replay is reproducible; for a device,
// CLOCK_MONOTONIC at grab (the HAL clock). Sequence numbers are the frame
// index. start() returns -ENODEV when the device or file cannot be opened.
#include <cstdint>
#include <memory>
#include <string>

#include "objslam/hal/hal.hpp"

namespace objslam::platform {

struct VideoCameraOptions {
  std::string path;  ///< video file; empty: use `index`
  int index = 0;     ///< /dev/video<index>
  int width = 0, height = 0;  ///< device only: requested size (0 = driver default)
  Intrinsics intrinsics;      ///< reported in every frame
};

class VideoCamera final : public hal::Camera {
 public:
  explicit VideoCamera(VideoCameraOptions options);
  ~VideoCamera() override;
  int start() override;
  void stop() override;
  bool read(hal::RgbdFrame& frame) override;
  /// A file after its last frame (a device never ends).
  bool at_end() const override;
  hal::CameraStats stats() const override;
  const char* name() const override { return label_.c_str(); }
  const std::string& last_error() const { return error_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string label_, error_;
};

}  // namespace objslam::platform
