#pragma once
// map.csv (a run's objects) and map_history.csv (snapshots of the map over
// time), the reading side. The writer is map_csv_text() / write_map_csv() in
// writers.hpp; the format is documented there and in docs/FORMATS.md:
//
//   map.csv          id,label,cx,cy,cz,ax,ay,az,qw,qx,qy,qz,observations[,shape][,instance]
//                    (shape: ellipsoid | box; absent: every row an ellipsoid)
//   map_history.csv  t,<the map.csv columns without instance>
#include <string>
#include <vector>

#include "objslam/core/geometry/se3.hpp"
#include "objslam/io/diag.hpp"

namespace objslam::io {

/// One estimated object (a row of map.csv or of map_history.csv).
struct EstObject {
  long id = -1;
  std::string label;
  Vec3 c = Vec3::Zero();       ///< centroid (world)
  Vec3 a = Vec3::Ones();       ///< semi-axes (m), > 0
  Mat3 R = Mat3::Identity();   ///< world <- quadric
  long observations = 0;
  long instance = -1;          ///< optional column; -1 when absent
  bool box = false;            ///< optional column shape = box: a are a box's half-extents
  int constrained = -1;        ///< optional column constrained (0 / 1); -1 when absent
  double t = 0;                ///< map_history.csv only: snapshot time (s)
};

/// Each returns false when the file cannot be opened or its header lacks a
/// required column (an error naming the file); a bad row is reported as
/// "file:line: error: ..." and skipped, so one bad line does not hide the
/// rest. Blank lines and lines starting with '#' are ignored; columns are
/// found by header name.
bool read_map_csv(const std::string& path, std::vector<EstObject>& out, Diagnostics& diag);
bool read_map_history_csv(const std::string& path, std::vector<EstObject>& out, Diagnostics& diag);

}  // namespace objslam::io
