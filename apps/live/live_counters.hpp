#pragma once
// objslam-live's counters: the summary in stats.txt, and the counts of its
// checkpoints (objslam/apps/checkpoint.hpp), restored on resume.
#include <cstdint>
#include <string>

#include "objslam/apps/checkpoint.hpp"

namespace objslam::live {

struct LiveCounters {
  std::uint64_t frames = 0;            ///< processed (detector + core)
  std::uint64_t frames_read = 0;       ///< delivered by the camera
  std::uint64_t keyframes = 0;
  std::uint64_t no_odometry = 0;       ///< processed without valid odometry (incl. no source)
  std::uint64_t odometry_stale = 0;    ///< odometry older than --odometry-max-age-ms: not used
  std::uint64_t duplicates = 0;        ///< same time stamp as the last frame: skipped
  std::uint64_t out_of_order = 0;      ///< older than the last frame: skipped
  std::uint64_t dropped_late = 0;      ///< arrived while the detector and core were busy (--realtime)
  std::uint64_t camera_stalls = 0;     ///< runs of empty reads that ended with a frame
  std::uint64_t camera_empty_reads = 0;
  std::uint64_t signals = 0;           ///< runs stopped by SIGINT/SIGTERM
  std::uint64_t checkpoints = 0;
  std::uint64_t resumes = 0;
  std::uint64_t decimations = 0;       ///< trajectory thinned (--max-trajectory)
};
/// "name value" lines of every counter, in a fixed order.
std::string counters_text(const LiveCounters& c);
/// The counters as a checkpoint's counts, and back (false with *bad, an unknown name).
checkpoint::Counts to_counts(const LiveCounters& c);
bool from_counts(const checkpoint::Counts& counts, LiveCounters* c, std::string* bad);

}  // namespace objslam::live
