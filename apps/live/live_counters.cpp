#include "live_counters.hpp"

#include <cstdio>

namespace objslam::live {
namespace {

using CounterField = checkpoint::CounterField<LiveCounters>;
constexpr CounterField kCounters[] = {
    {"frames", &LiveCounters::frames},
    {"frames_read", &LiveCounters::frames_read},
    {"keyframes", &LiveCounters::keyframes},
    {"frames_without_odometry", &LiveCounters::no_odometry},
    {"odometry_stale", &LiveCounters::odometry_stale},
    {"frames_duplicate", &LiveCounters::duplicates},
    {"frames_out_of_order", &LiveCounters::out_of_order},
    {"frames_dropped_late", &LiveCounters::dropped_late},
    {"camera_stalls", &LiveCounters::camera_stalls},
    {"camera_empty_reads", &LiveCounters::camera_empty_reads},
    {"signals", &LiveCounters::signals},
    {"checkpoints", &LiveCounters::checkpoints},
    {"resumes", &LiveCounters::resumes},
    {"trajectory_decimations", &LiveCounters::decimations},
};

}  // namespace

std::string counters_text(const LiveCounters& c) {
  std::string s;
  char b[96];
  for (const CounterField& f : kCounters) {
    std::snprintf(b, sizeof b, "%s %llu\n", f.name, static_cast<unsigned long long>(c.*f.field));
    s += b;
  }
  return s;
}

checkpoint::Counts to_counts(const LiveCounters& c) { return checkpoint::to_counts(c, kCounters); }

bool from_counts(const checkpoint::Counts& counts, LiveCounters* c, std::string* bad) {
  return checkpoint::from_counts(counts, kCounters, c, bad);
}

}  // namespace objslam::live
