#pragma once
// Checkpoints of a program that feeds the core frame by frame: what
// `objslam-live --resume DIR` and objslam_ros's `~resume` continue from.
//
// Design (docs/PLATFORM.md, "Checkpoints and --resume"): a checkpoint is a
// journal of the core's inputs, not a dump of the System. Every processed
// frame's time stamp, odometry (valid flag and the pose's 12 doubles),
// accelerometer sample and detections (box, score, label) are journalled with
// 17 significant digits, so they read back to the same bits; the core is
// deterministic, so feeding the journal to a fresh System rebuilds its state
// exactly, without a serialiser of the solver's and the tracker's internals
// that would have to follow every change of the core. The depth images are
// either read again from a recorded source on resume (objslam-live), or kept
// as the core saw them in depth segments (objslam_ros: a topic cannot be
// read again), raw, so that they too read back to the same bits.
//
// Files, in OUT/checkpoint/: journal-NNNNNN.txt, one per checkpoint, the
// frames since the previous one (so a checkpoint costs what it adds, not the
// whole run), depth-NNNNNN.bin beside it when its frames' depth is journalled,
// and checkpoint.txt, the manifest: how many segments, the
// program's counters and a fingerprint of the map and pose at the checkpoint.
// Each is written atomically (io/atomic_file.hpp) and the manifest last: a run
// killed between the two leaves the previous checkpoint whole (the orphan
// segment is overwritten by the next one).
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "objslam/core/geometry/se3.hpp"
#include "objslam/core/types.hpp"
#include "objslam/io/diag.hpp"

namespace objslam {
class System;
}

namespace objslam::checkpoint {

/// One processed frame, as the core received it (depth aside).
struct JournalFrame {
  std::int64_t t_ns = 0;
  bool odom_valid = false;
  Pose odom;
  bool accel_valid = false;        ///< an 'a' line: the accelerometer sample the core was given
  Vec3 accel = Vec3::Zero();
  std::vector<Detection> detections;
  bool finish_after = false;       ///< an 'F' line: System::finish ran after this frame
};

/// Appends one frame's journal lines to `out`.
void append_journal(const JournalFrame& f, std::string* out);
/// The frames of one segment; errors (file:line) into diag.
bool parse_journal(const std::string& text, const std::string& path, std::vector<JournalFrame>* frames,
                   io::Diagnostics& diag);

/// A program's counters by name, in its own order ("count NAME VALUE" lines).
using Counts = std::vector<std::pair<std::string, std::uint64_t>>;

/// One counter of a program's counters struct C: its name in the counts.
template <class C>
struct CounterField {
  const char* name;
  std::uint64_t C::*field;
};
/// The counters of c named by a table of its fields, in the table's order.
template <class C, std::size_t N>
Counts to_counts(const C& c, const CounterField<C> (&table)[N]) {
  Counts counts;
  for (const CounterField<C>& f : table) counts.emplace_back(f.name, c.*f.field);
  return counts;
}
/// Back into *c; false with *bad, a name the table does not have.
template <class C, std::size_t N>
bool from_counts(const Counts& counts, const CounterField<C> (&table)[N], C* c, std::string* bad) {
  for (const auto& [name, value] : counts) {
    const CounterField<C>* cf = nullptr;
    for (const CounterField<C>& f : table)
      if (name == f.name) cf = &f;
    if (!cf) return *bad = name, false;
    c->*cf->field = value;
  }
  return true;
}

struct Manifest {
  std::string program = "objslam-live";  ///< the first line: "<program> checkpoint 1"
  std::string camera;            ///< objslam-live's --camera argument; objslam_ros's image topic
  std::uint64_t segments = 0;
  std::uint64_t journal_frames = 0;
  std::int64_t last_t_ns = 0;
  bool depth = false;            ///< the journalled frames had depth
  std::uint64_t fingerprint = 0; ///< checkpoint::fingerprint() of the System at the checkpoint
  Intrinsics K;                  ///< the core was started with these
  Counts counts;
};
std::string manifest_text(const Manifest& m);
/// m->program must be set to the program whose checkpoint is expected.
bool parse_manifest(const std::string& text, const std::string& path, Manifest* m, io::Diagnostics& diag);
std::string segment_name(std::uint64_t k);  ///< "journal-000001.txt"

/// FNV-1a over the map (every landmark, confirmed or not: id, label,
/// observations, the quadric's bits), the current pose's bits and the frame
/// and keyframe counts: equal only when two Systems are in the same state, so
/// that a resume can check that replaying the journal rebuilt the
/// checkpointed core bit for bit.
std::uint64_t fingerprint(const System& sys);

/// A journalled depth image: the view's kind, size and scale, its rows packed.
struct DepthFrame {
  std::int64_t t_ns = 0;
  DepthView::Kind kind = DepthView::Kind::kNone;
  int width = 0, height = 0;
  double metres_per_unit = 0;
  std::string bytes;
  DepthView view() const;
};
std::string depth_segment_name(std::uint64_t k);  ///< "depth-000001.bin"

/// A run's journal in DIR (OUT/checkpoint): the frames since the last
/// checkpoint in memory, the segments written so far on disk.
class Journal {
 public:
  explicit Journal(std::string dir) : dir_(std::move(dir)) {}
  const std::string& dir() const { return dir_; }
  /// A processed frame; with `depth` (valid) also its depth image, raw.
  void add(const JournalFrame& f, const DepthView* depth = nullptr);
  /// Marks the last added frame (pending or already in a segment: then the
  /// marker goes into the next segment, before its first frame) as followed
  /// by System::finish.
  void add_finish();
  std::uint64_t pending_frames() const { return pending_frames_; }
  std::uint64_t frames() const { return journal_frames_ + pending_frames_; }
  std::uint64_t segments() const { return segments_; }
  /// Step 1 of a checkpoint: DIR created, the pending frames as the next
  /// segment (nothing when there are none). False with the error in diag.
  bool write_segment(io::Diagnostics& diag);
  /// Step 2, the commit point: the manifest, its segments and frame counts
  /// filled in. Between the two steps a program writes its outputs.
  bool commit(Manifest m, io::Diagnostics& diag);
  /// Reads DIR/checkpoint.txt (m->program set by the caller) and every segment
  /// it lists, checks the frame count; the journal then goes on from there.
  /// With `depth`, the journalled depth images too (by time stamp, packed rows).
  bool load(Manifest* m, std::vector<JournalFrame>* frames, io::Diagnostics& diag, std::vector<DepthFrame>* depth = nullptr);
  /// Forgets the frames added since the last segment (a resume's replay of
  /// frames that are in the journal already).
  void discard_pending();
  /// A new map (objslam_ros's ~reset): the next checkpoint starts the journal
  /// again at segment 1 (the older segments are orphans, overwritten in turn).
  void restart();
  std::string manifest_path() const { return dir_ + "/checkpoint.txt"; }

 private:
  std::string dir_;
  std::string pending_, pending_depth_;
  std::uint64_t pending_frames_ = 0, segments_ = 0, journal_frames_ = 0;
};

}  // namespace objslam::checkpoint
