#pragma once
// The rows the run writers take (writers.hpp), from a running objslam::System:
// `objslam run` (sim/runner) and `objslam-live` (apps/live) both build
// their map.csv from these, so that both write the same file. Header-only:
// io's own sources do not link the core pipeline (the fuzzers compile them
// alone).
#include <Eigen/Geometry>
#include <vector>

#include "objslam/core/pipeline/system.hpp"
#include "objslam/io/writers.hpp"

namespace objslam::io {

/// Map rows of the system's landmarks (confirmed ones only unless `all`).
inline std::vector<MapRow> map_rows(const System& sys, bool all = false) {
  std::vector<MapRow> rows;
  LandmarkInfo li;
  for (std::size_t i = 0; i < sys.num_landmarks(); ++i) {
    if (!sys.landmark(i, &li)) continue;
    if (!all && !li.confirmed) continue;
    MapRow r;
    r.id = li.id;
    r.label = li.label.c_str();
    r.c = li.q.t;
    r.a = li.q.s;
    r.q = Eigen::Quaterniond(li.q.R);
    r.q.normalize();
    r.observations = static_cast<int>(li.observations);
    r.instance = li.instance;
    r.box = li.q.is_box();
    r.constrained = li.constrained ? 1 : 0;
    rows.push_back(r);
  }
  return rows;
}

}  // namespace objslam::io
