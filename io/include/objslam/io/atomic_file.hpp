#pragma once
// Atomic file replacement: the content is written to a temporary file in the
// target's folder (".<name>.tmp.<pid>"), flushed with fsync, then renamed over
// the target, and the folder is fsynced. A reader sees either the old file
// or the complete new one, never a partial write; on any failure the
// temporary file is removed and the old file is left untouched.
#include <string>

#include "objslam/io/diag.hpp"

namespace objslam::io {

/// False on failure, with an error in diag: the path (line 0) and what failed
/// ("rename failed: Permission denied").
bool write_file_atomic(const std::string& path, const std::string& content, Diagnostics& diag);

/// Fault injection for tests: the next write_file_atomic fails at the given
/// step (after the temporary file is written partly, or just before the
/// rename), then the fault resets to kNone.
enum class AtomicWriteFault { kNone, kPartialWrite, kBeforeRename };
void set_atomic_write_fault_for_testing(AtomicWriteFault f);

}  // namespace objslam::io
