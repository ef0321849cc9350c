#pragma once
// hal::Camera over libcamera (Debian's 0.0.3): a colour-only camera.
//
// Life cycle (as libcamera's simple-cam): CameraManager::start -> pick a
// camera -> acquire -> generateConfiguration({Viewfinder}) -> set size and
// a preferred pixel format -> validate -> configure -> FrameBufferAllocator
// allocates the stream's buffers, each is mmap'ed ONCE, one Request per
// buffer is created ONCE -> connect requestCompleted -> start -> queue all.
//
// Threads: requestCompleted runs in libcamera's thread; the slot only reads
// the timestamp/sequence and pushes {request, t_ns, sequence} into a
// fixed-size lock-free FrameQueue (no allocation). read() (pipeline thread)
// pops, converts the mapped buffer to packed RGB8 (stride-aware) into a
// buffer allocated at start(), and recycles the request with
// reuse(ReuseBuffers) + queueRequest. When the queue is full the slot
// recycles the request at once and the frame is counted as dropped.
//
// Clock: t_ns = controls::SensorTimestamp (ns, CLOCK_MONOTONIC on Linux V4L2
// pipelines), falling back to the buffer's metadata timestamp. The HAL clock
// offset is decided once, on the first frame: 0 when the sensor time is
// within 10 s of CLOCK_MONOTONIC (the normal case), otherwise the offset that
// maps the first frame to "now" in CLOCK_MONOTONIC.
//
// Drops: sequence gaps (FrameMetadata::sequence) and timestamp gaps
// (> 1.5 periods) are counted by hal::DropDetector; frames refused by the
// full queue are counted in dropped_sequence too (their sequence is skipped).
//
// Watchdog: when no frame completed for `stall_timeout_ms`, read() stops and
// restarts the camera (requests re-queued), counting stats().restarts.
//
// Errors: 0 or negative errno. No camera present: start() returns -ENODEV and
// last_error() says "no camera found".
#include <cstdint>
#include <memory>
#include <string>

#include "objslam/hal/hal.hpp"

namespace objslam::platform {

struct LibcameraOptions {
  std::string camera_id;          ///< empty: the first camera
  int width = 640, height = 480;  ///< requested; validate() may adjust
  int buffer_count = 4;           ///< requested buffers (= requests)
  int read_timeout_ms = 200;      ///< read() waits at most this long
  int stall_timeout_ms = 1000;    ///< watchdog: restart after this long without frames
  int max_restarts = 10;          ///< give up (read() false) after this many
  Intrinsics intrinsics;          ///< reported in every frame (libcamera has none)
};

class LibcameraCamera final : public hal::Camera {
 public:
  explicit LibcameraCamera(LibcameraOptions options = {});
  ~LibcameraCamera() override;
  LibcameraCamera(const LibcameraCamera&) = delete;
  LibcameraCamera& operator=(const LibcameraCamera&) = delete;

  int start() override;
  void stop() override;
  bool read(hal::RgbdFrame& frame) override;
  hal::CameraStats stats() const override;
  const char* name() const override;

  /// Human-readable reason of the last failure ("" when none).
  const std::string& last_error() const;
  /// Frames refused by the full completion queue.
  std::uint64_t queue_refused() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace objslam::platform
