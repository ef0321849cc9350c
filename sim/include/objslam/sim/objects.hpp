#pragma once
// objects.csv (optional ground truth): header
//   instance,label,cx,cy,cz,dx,dy,dz,qw,qx,qy,qz
// box centre c in world, full extents d along the box's own axes (> 0),
// rotation world<-box as a unit quaternion (normalised on read; zero is an
// error). Malformed rows: warning "file:line: ..." and skipped; a repeated
// instance id is reported and skipped (first kept).
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "objslam/core/types.hpp"
#include "objslam/io/diag.hpp"
#include "objslam/sim/io_names.hpp"

namespace objslam::sim {

struct ObjectRow {
  int instance = -1;
  std::string label;
  Vec3 c = Vec3::Zero();
  Vec3 d = Vec3::Ones();  ///< full extents
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  long line = 0;
};

bool parse_objects_csv(const std::string& text, const std::string& file, std::vector<ObjectRow>& out,
                       Diagnostics& diag);
bool read_objects_csv(const std::string& path, std::vector<ObjectRow>& out, Diagnostics& diag);
/// objects.csv text (%.6f; quaternion sign with qw >= 0).
std::string objects_csv_text(const std::vector<ObjectRow>& rows);
bool write_objects_csv(const std::string& path, const std::vector<ObjectRow>& rows, Diagnostics& diag);

}  // namespace objslam::sim
