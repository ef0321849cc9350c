#pragma once
// The "empty" backend of every interface: for a build or a robot without the
// device. Each reports "no device" cleanly: Camera::start returns -ENODEV,
// every read/update/detect returns false and leaves its output untouched.
#include "objslam/hal/hal.hpp"

namespace objslam::hal {

class StubCamera final : public Camera {
 public:
  int start() override;
  void stop() override {}
  bool read(RgbdFrame& frame) override;
  CameraStats stats() const override { return {}; }
  const char* name() const override { return "stub camera (no device)"; }
};

class StubOdometry final : public OdometrySource {
 public:
  bool update(const RgbdFrame& frame, OdometryMeasurement& out) override;
  const char* name() const override { return "stub odometry (no device)"; }
};

class StubDetector final : public Detector {
 public:
  bool detect(const RgbdFrame& frame, DetectionList& out) override;
  const char* name() const override { return "stub detector (no device)"; }
};

class StubImu final : public Imu {
 public:
  bool read(std::int64_t t_ns, ImuSample& out) override;
  const char* name() const override { return "stub imu (no device)"; }
};

}  // namespace objslam::hal
