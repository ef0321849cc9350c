#pragma once
// Hardware-abstraction interfaces (plain data + pure interfaces). No OpenCV
// or libcamera type appears here; backends live in platform/ (real devices)
// and sim/ (dataset replay), and a firmware image links only the ones it uses.
//
// Clock domain: every t_ns is int64 nanoseconds in the HAL clock, which is
// CLOCK_MONOTONIC on a robot (libcamera's SensorTimestamp domain) and the
// dataset's own timestamps (seconds * 1e9) in replay. The replay backend owns
// its clock; the core never reads wall time.
#include <cstdint>

#include "objslam/core/geometry/se3.hpp"
#include "objslam/core/static_vector.hpp"
#include "objslam/core/types.hpp"

namespace objslam::hal {

/// A colour image view (caller- or backend-owned memory).
struct ColourView {
  enum class Format : std::uint8_t { kNone, kRGB8, kBGR8, kGray8 };
  Format format = Format::kNone;
  const std::uint8_t* data = nullptr;
  int width = 0, height = 0;
  std::size_t stride_bytes = 0;
  bool valid() const { return format != Format::kNone && data && width > 0 && height > 0; }
};

/// One frame of an RGB-D (or colour-only) camera, filled by Camera::read into
/// a caller-owned struct. The views stay valid until the next read().
struct RgbdFrame {
  std::int64_t t_ns = 0;        ///< HAL clock
  std::uint64_t sequence = 0;   ///< device sequence number
  ColourView colour;
  DepthView depth;              ///< kind == kNone for monocular cameras
  Intrinsics intrinsics;
};

struct CameraStats {
  std::uint64_t delivered = 0;
  std::uint64_t dropped_sequence = 0;   ///< gaps in sequence numbers
  std::uint64_t dropped_timestamp = 0;  ///< gaps in timestamps (> 1.5 frame periods)
  std::uint64_t restarts = 0;           ///< watchdog restarts after a stall
};

class Camera {
 public:
  virtual ~Camera() = default;
  /// 0 on success, a negative errno-style code otherwise (e.g. -ENODEV).
  virtual int start() = 0;
  virtual void stop() = 0;
  /// Fills `frame`; false when no frame is available (end of stream, stall
  /// or no device). Never blocks longer than the backend's documented bound.
  virtual bool read(RgbdFrame& frame) = 0;
  /// True once a finite source (a file, a recorded sequence) has delivered
  /// its last frame, so that a caller can tell the end of the stream from a
  /// stall (read() false, more to come). Devices never end.
  virtual bool at_end() const { return false; }
  virtual CameraStats stats() const = 0;
  virtual const char* name() const = 0;
};

/// An odometry measurement: either an absolute pose T_w_c in the odometry
/// frame, or a relative motion T_prev_cur since the previous measurement.
struct OdometryMeasurement {
  enum class Kind : std::uint8_t { kAbsolute, kRelative };
  Kind kind = Kind::kAbsolute;
  std::int64_t t_ns = 0;
  Pose pose;                              ///< T_w_c (absolute) or T_prev_cur (relative)
  Mat6 covariance = Mat6::Identity() * 1e-4;  ///< tangent (rho, phi) order, see se3.hpp
  bool valid = false;                     ///< false: tracking lost for this frame
};

class OdometrySource {
 public:
  virtual ~OdometrySource() = default;
  /// Odometry for the frame (backends may use its images, e.g. visual
  /// odometry). False when no estimate is available.
  virtual bool update(const RgbdFrame& frame, OdometryMeasurement& out) = 0;
  virtual const char* name() const = 0;
};

using DetectionList = StaticVector<Detection, cap::kMaxDetections>;

class Detector {
 public:
  virtual ~Detector() = default;
  /// Detections of the frame into a caller-owned list (overflow is refused
  /// by the list and counted by the backend).
  virtual bool detect(const RgbdFrame& frame, DetectionList& out) = 0;
  virtual const char* name() const = 0;
};

struct ImuSample {
  std::int64_t t_ns = 0;
  Vec3 accel = Vec3::Zero();  ///< specific force in the camera frame, m/s^2
};

class Imu {
 public:
  virtual ~Imu() = default;
  /// The newest accelerometer sample at or before t_ns; false if none.
  virtual bool read(std::int64_t t_ns, ImuSample& out) = 0;
  virtual const char* name() const = 0;
};

}  // namespace objslam::hal
