#pragma once
// Thread CPU time for the core benchmarks (objslam-bench-solver,
// objslam-bench-system): immune to preemption by other processes on a
// shared machine, unlike wall time.
#include <ctime>

namespace objslam::bench {
inline double thread_cpu_ms() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}
}  // namespace objslam::bench
