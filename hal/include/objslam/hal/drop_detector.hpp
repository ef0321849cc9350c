#pragma once
// Dropped-frame detection from two independent signals:
//  - sequence numbers: a jump of k > 1 between consecutive frames means k-1
//    frames were lost (device or driver side, e.g. no free buffer);
//  - timestamps: a gap of more than `gap_factor` nominal frame periods means
//    round(dt / period) - 1 frames were lost (catches drops that the sequence
//    counter hides, e.g. a restarted stream or a backend whose sequence is
//    the request's own counter).
// The nominal period is either given (configure) or learnt as the smallest
// positive interval seen so far (drops only make intervals longer).
// Plain counters, no allocation, no clock: the caller passes t_ns.
#include <cstdint>

#include "objslam/hal/hal.hpp"

namespace objslam::hal {

class DropDetector {
 public:
  /// period_ns <= 0: learn the period from the stream. gap_factor > 1.
  void configure(std::int64_t period_ns, double gap_factor = 1.5);
  /// Forget the previous frame (e.g. after a camera restart) but keep counts.
  void reset_stream();
  /// Observe one delivered frame.
  void observe(std::uint64_t sequence, std::int64_t t_ns);

  std::uint64_t delivered() const { return delivered_; }
  std::uint64_t dropped_sequence() const { return dropped_sequence_; }
  std::uint64_t dropped_timestamp() const { return dropped_timestamp_; }
  /// Frames whose sequence or timestamp did not increase (counted, not dropped).
  std::uint64_t out_of_order() const { return out_of_order_; }
  std::int64_t period_ns() const { return period_ns_; }
  /// Copies the counters into a CameraStats (restarts untouched).
  void fill(CameraStats& s) const;

 private:
  std::int64_t period_ns_ = 0;
  bool learn_period_ = true;
  double gap_factor_ = 1.5;
  bool have_prev_ = false;
  std::uint64_t prev_seq_ = 0;
  std::int64_t prev_t_ns_ = 0;
  std::uint64_t delivered_ = 0;
  std::uint64_t dropped_sequence_ = 0;
  std::uint64_t dropped_timestamp_ = 0;
  std::uint64_t out_of_order_ = 0;
};

}  // namespace objslam::hal
