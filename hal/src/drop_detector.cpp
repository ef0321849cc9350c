#include "objslam/hal/drop_detector.hpp"

#include <cmath>

namespace objslam::hal {

void DropDetector::configure(std::int64_t period_ns, double gap_factor) {
  learn_period_ = period_ns <= 0;
  period_ns_ = period_ns > 0 ? period_ns : 0;
  gap_factor_ = (gap_factor > 1.0 && std::isfinite(gap_factor)) ? gap_factor : 1.5;
}

void DropDetector::reset_stream() { have_prev_ = false; }

void DropDetector::observe(std::uint64_t sequence, std::int64_t t_ns) {
  ++delivered_;
  if (!have_prev_) {
    have_prev_ = true;
    prev_seq_ = sequence;
    prev_t_ns_ = t_ns;
    return;
  }
  bool in_order = true;
  if (sequence > prev_seq_) {
    dropped_sequence_ += sequence - prev_seq_ - 1;
  } else {
    in_order = false;
  }
  const std::int64_t dt = t_ns - prev_t_ns_;
  if (dt > 0) {
    if (learn_period_ && (period_ns_ == 0 || dt < period_ns_)) period_ns_ = dt;
    if (period_ns_ > 0) {
      const double ratio = static_cast<double>(dt) / static_cast<double>(period_ns_);
      if (ratio > gap_factor_) {
        const long long k = std::llround(ratio) - 1;
        dropped_timestamp_ += static_cast<std::uint64_t>(k < 1 ? 1 : k);
      }
    }
  } else {
    in_order = false;
  }
  if (!in_order) ++out_of_order_;
  prev_seq_ = sequence;
  prev_t_ns_ = t_ns;
}

void DropDetector::fill(CameraStats& s) const {
  s.delivered = delivered_;
  s.dropped_sequence = dropped_sequence_;
  s.dropped_timestamp = dropped_timestamp_;
}

}  // namespace objslam::hal
