#pragma once
// A fault-injecting wrapper around the hal interfaces, for tests and for
// trying a program's fault handling on a recorded stream: the faults a robot
// meets (issue 16), injected at fixed, reproducible points of the stream.
//
// A plan is a comma-separated list of events, each `kind:at[:arg]`, where
// `at` counts from 0 the frames of the inner camera (a duplicate is not a new
// one) or the calls of the wrapped detector or odometry:
//   stall:F:N     camera: after F frames, N reads deliver nothing, then the
//                 stream comes back where it stopped (nothing lost)
//   dup:F         camera: frame F is delivered twice (same t_ns and sequence)
//   swap:F        camera: frames F and F+1 are delivered in reverse order
//   signal:F:SIG  camera: SIG (TERM or INT) is raised just before frame F
//                 is delivered: a signal at a known frame
//   slow:D:MS     detector: call D takes MS milliseconds longer (virtual
//                 time, see below)
//   stale:O:N     odometry: calls O..O+N-1 return the measurement of call
//                 O-1 again, old time stamp included (a source that stopped
//                 updating)
// e.g. "stall:10:5,dup:3,swap:7,slow:12:250,stale:20:4,signal:25:TERM".
//
// The slow detector does not sleep: it reports the latency it adds
// (FaultyDetector::last_latency_ns), and a program that paces itself by the
// frame period takes that as the detector's time. Like the simulator's clock
// (STYLE.md: the simulator owns the clock) this keeps a test of "the detector
// is slower than the camera" independent of the machine's load.
//
// Frame copies for swap are sized on first use (std::vector): the wrappers
// are desktop and test code, built as objslam_hal_faults (hal/faults/), not
// into objslam_hal, whose objects stay free of operator new.
#include <cstdint>
#include <string>
#include <vector>

#include "objslam/hal/hal.hpp"

namespace objslam::hal {

struct FaultEvent {
  enum class Kind : std::uint8_t { kStall, kDuplicate, kSwap, kSignal, kSlow, kStale };
  Kind kind = Kind::kStall;
  std::uint64_t at = 0;  ///< call index of the wrapped interface (0-based)
  std::uint64_t arg = 0; ///< stall: reads; slow: ms; stale: calls; signal: the signal number
};

struct FaultPlan {
  std::vector<FaultEvent> events;
  bool empty() const { return events.empty(); }
};

/// Parses a plan (grammar above). False with `error` naming the event
/// ("event 2 'swap': wants swap:F") on a malformed plan.
bool parse_fault_plan(const std::string& text, FaultPlan* plan, std::string* error);

/// What the wrappers injected (to compare with what a program detected).
struct FaultCounts {
  std::uint64_t stalled_reads = 0, duplicates = 0, swaps = 0, signals = 0, slow_calls = 0, stale_calls = 0;
};

class FaultyCamera final : public Camera {
 public:
  /// `inner` must outlive the wrapper; start/stop/stats/at_end go to it.
  FaultyCamera(Camera& inner, const FaultPlan& plan);
  int start() override { return inner_.start(); }
  void stop() override { inner_.stop(); }
  bool read(RgbdFrame& frame) override;
  /// The inner camera's counters: the wrapper's faults are not the device's.
  CameraStats stats() const override { return inner_.stats(); }
  /// At the end only when the inner stream ended and nothing is held back.
  bool at_end() const override { return !have_held_ && inner_.at_end(); }
  const char* name() const override { return inner_.name(); }
  const FaultCounts& injected() const { return counts_; }

 private:
  /// A deep copy of a frame whose inner views will be overwritten.
  struct Held {
    RgbdFrame frame;
    std::vector<std::uint8_t> colour, depth;
  };
  bool pending(FaultEvent::Kind k, std::uint64_t at, FaultEvent* ev = nullptr) const;
  void hold(const RgbdFrame& f);

  Camera& inner_;
  FaultPlan plan_;
  FaultCounts counts_;
  std::uint64_t delivered_ = 0;   ///< frames handed out (the `at` of camera events)
  std::uint64_t stall_left_ = 0;
  std::uint64_t stall_done_at_ = UINT64_MAX;  ///< a stall at this index has run
  bool signalled_at_done_ = false;
  std::uint64_t signalled_at_ = UINT64_MAX;
  bool repeat_last_ = false;      ///< dup: hand `last_` out again
  RgbdFrame last_;
  bool have_held_ = false;        ///< swap: the earlier frame, delivered next
  Held held_;
};

/// What the detector and odometry wrappers share: the plan, what they
/// injected, and how many calls they have seen (the `at` of their events).
class FaultState {
 public:
  explicit FaultState(const FaultPlan& plan) : plan_(plan) {}
  const FaultCounts& injected() const { return counts_; }

 protected:
  FaultPlan plan_;
  FaultCounts counts_;
  std::uint64_t calls_ = 0;
};

class FaultyDetector final : public Detector, public FaultState {
 public:
  FaultyDetector(Detector& inner, const FaultPlan& plan) : FaultState(plan), inner_(inner) {}
  bool detect(const RgbdFrame& frame, DetectionList& out) override;
  const char* name() const override { return inner_.name(); }
  /// The latency the last detect() added (0 unless a slow event hit it).
  std::int64_t last_latency_ns() const { return last_latency_ns_; }

 private:
  Detector& inner_;
  std::int64_t last_latency_ns_ = 0;
};

class FaultyOdometry final : public OdometrySource, public FaultState {
 public:
  FaultyOdometry(OdometrySource& inner, const FaultPlan& plan) : FaultState(plan), inner_(inner) {}
  bool update(const RgbdFrame& frame, OdometryMeasurement& out) override;
  const char* name() const override { return inner_.name(); }

 private:
  OdometrySource& inner_;
  bool have_last_ = false, last_ok_ = false;
  OdometryMeasurement last_;
};

}  // namespace objslam::hal
