#pragma once
// Thread CPU time for the core benchmarks (objslam-bench-solver,
// objslam-bench-system): immune to preemption by other processes on a
// shared machine, unlike wall time.
#include <cstdint>
#include <cstring>
#include <ctime>

namespace objslam::bench {
inline double thread_cpu_ms() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

/// FNV-1a over the bits of doubles: a fingerprint of a run's results, equal
/// only when every value is bit-identical (checks that a speed-up changed
/// nothing).
struct Fingerprint {
  std::uint64_t h = 1469598103934665603ULL;
  void add(const double* v, int n) {
    for (int i = 0; i < n; ++i) {
      std::uint64_t b;
      std::memcpy(&b, v + i, sizeof b);
      for (int k = 0; k < 8; ++k) {
        h ^= (b >> (8 * k)) & 0xffu;
        h *= 1099511628211ULL;
      }
    }
  }
};
}  // namespace objslam::bench
