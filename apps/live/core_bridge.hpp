#pragma once
// The one place where objslam-live calls the core (objslam::System,
// core/include/objslam/core/pipeline/system.hpp). Its map.csv is written by
// io's writer from io::map_rows(), as `objslam run` writes it.
#include <memory>
#include <string>

#include "objslam/core/status.hpp"
#include "objslam/hal/hal.hpp"
#include "objslam/io/diag.hpp"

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
  /// Allocates the core once: the core's Status (System::init), which the
  /// program prints ("core init failed: ..."): no file is involved.
  /// odometry_expected: there is an odometry source (SystemConfig); false
  /// for a monocular camera alone (the map is built with the camera held).
  Status init(const Intrinsics& K, bool odometry_expected);
  /// Stage 1 (tracking, association, initialisation) and stage 2 (solve),
  /// separate so the caller can time them.
  bool track(const CoreFrame& f);
  void optimize();
  void finish();
  Pose pose() const;
  /// False before the first odometry and inside an odometry gap: the frame
  /// has no pose of its own and is not written to trajectory.txt (as in
  /// `objslam run`).
  bool pose_valid() const;
  std::size_t landmarks() const;
  /// The last frame became a keyframe (checkpoints are counted in keyframes).
  bool last_was_keyframe() const;
  /// checkpoint::fingerprint of the System: equal only when two cores are
  /// in the same state, so that --resume can check that replaying the
  /// journal rebuilt the checkpointed core bit for bit.
  std::uint64_t fingerprint() const;
  /// "name value" lines of the core's odometry counters (gaps held and
  /// bridged, frames before the first odometry) for stats.txt.
  std::string counters_text() const;
  /// Writes map.csv (confirmed landmarks, the format of `objslam run`,
  /// io/writers.hpp) atomically with fsync.
  /// False (and an error naming path in diag) on failure.
  bool write_map(const std::string& path, io::Diagnostics& diag) const;
  const char* description() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace objslam::live
