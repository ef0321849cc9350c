#pragma once
// The one place where objslam-live calls the core. With the core pipeline
// (objslam::System, core/include/objslam/core/pipeline/system.hpp, detected by
// CMake: OBJSLAM_HAVE_SYSTEM) it runs the SLAM back end; without it the
// bridge passes the odometry pose through and keeps no landmarks, so the
// rest of the program (camera, detector, odometry, outputs) still runs.
#include <memory>
#include <string>

#include "objslam/hal/hal.hpp"

namespace objslam::live {

struct CoreFrame {
  std::int64_t t_ns = 0;
  const hal::DetectionList* detections = nullptr;
  DepthView depth;
  hal::OdometryMeasurement odom;
};

class CoreBridge {
 public:
  CoreBridge();
  ~CoreBridge();
  /// Allocates the core once. False with a message on failure.
  /// odometry_expected: there is an odometry source (SystemConfig); false
  /// for a monocular camera alone (the map is built with the camera held).
  bool init(const Intrinsics& K, bool odometry_expected, std::string* error);
  /// Stage 1 (tracking, association, initialisation) and stage 2 (solve),
  /// separate so the caller can time them.
  bool track(const CoreFrame& f);
  void optimise();
  void finish();
  Pose pose() const;
  std::size_t landmarks() const;
  /// Writes the map CSV atomically (temp file + rename).
  bool write_map(const std::string& path, std::string* error) const;
  const char* description() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace objslam::live
