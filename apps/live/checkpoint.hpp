#pragma once
// objslam-live's checkpoints: what `--resume DIR` continues from.
//
// Design (docs/PLATFORM.md, "Checkpoints and --resume"): a checkpoint is a
// journal of the core's inputs, not a dump of the System. Every processed
// frame's time stamp, odometry (valid flag and the pose's 12 doubles) and
// detections (box, score, label) are journalled with 17 significant digits,
// so they read back to the same bits; the core is deterministic, so feeding
// the journal to a fresh System rebuilds its state exactly, without a
// serialiser of the solver's and the tracker's internals that would have to
// follow every change of the core. What the journal does not hold is the
// depth image: a source that has depth (a recorded dataset) is read again on
// resume for the journalled frames' depth (and to rebuild the visual
// odometry's keyframe); a live device cannot be read again, so a live run
// with depth cannot be resumed exactly and --resume refuses it.
//
// Files, in OUT/checkpoint/: journal-NNNNNN.txt, one per checkpoint, the
// frames since the previous one (so a checkpoint costs what it adds, not the
// whole run), and checkpoint.txt, the manifest: how many segments, the loop's
// counters and a fingerprint of the map and pose at the checkpoint. Each is
// written atomically (io/atomic_file.hpp) and the manifest last: a run killed
// between the two leaves the previous checkpoint whole (the orphan segment is
// overwritten by the next one).
#include <cstdint>
#include <string>
#include <vector>

#include "objslam/core/types.hpp"
#include "objslam/hal/hal.hpp"
#include "objslam/io/diag.hpp"

namespace objslam::live {

/// One processed frame, as the core received it (depth aside).
struct JournalFrame {
  std::int64_t t_ns = 0;
  bool odom_valid = false;
  Pose odom;
  std::vector<Detection> detections;
};

/// Appends one frame's journal lines to `out`.
void append_journal(const JournalFrame& f, std::string* out);
/// The frames of one segment; errors (file:line) into diag.
bool parse_journal(const std::string& text, const std::string& path, std::vector<JournalFrame>* frames,
                   io::Diagnostics& diag);

/// The loop's counters, also the summary in stats.txt; restored on resume.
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

struct Manifest {
  std::string camera;            ///< the --camera argument of the run
  std::uint64_t segments = 0;
  std::uint64_t journal_frames = 0;
  std::int64_t last_t_ns = 0;
  bool depth = false;            ///< the journalled frames had depth
  std::uint64_t fingerprint = 0; ///< CoreBridge::fingerprint() at the checkpoint
  Intrinsics K;                  ///< the core was started with these
  LiveCounters counters;
};
std::string manifest_text(const Manifest& m);
bool parse_manifest(const std::string& text, const std::string& path, Manifest* m, io::Diagnostics& diag);
std::string segment_name(std::uint64_t k);  ///< "journal-000001.txt"

}  // namespace objslam::live
