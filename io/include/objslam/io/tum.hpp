#pragma once
// TUM RGB-D text formats (https://cvg.cit.tum.de/data/datasets/rgbd-dataset/file_formats):
//   rgb.txt / depth.txt      "timestamp path"
//   associate.txt            "t_rgb rgb_path t_depth depth_path" (associate.py's output)
//   groundtruth.txt, odometry.txt   "timestamp tx ty tz qx qy qz qw"  (T_w_c)
//   accelerometer.txt        "timestamp ax ay az"
// '#' lines are comments; fields are separated by blanks, tabs or commas (as
// TUM's associate.py accepts). Timestamps are read exactly into int64 ns.
//
// Every malformed line is a warning "file:line: ..." and is skipped: wrong
// field count, non-numeric / NaN / Inf value, zero quaternion, a timestamp
// equal to the previous one (duplicate: first kept) or smaller than it (out of
// order). Nothing already read is lost.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "objslam/core/geometry/se3.hpp"
#include "objslam/io/diag.hpp"

namespace objslam::io {

struct TimedPath {
  std::int64_t t_ns = 0;
  std::string path;  ///< as written in the file (relative to the dataset folder)
  long line = 0;
};

/// A trajectory line's numbers as written, for callers that resample the
/// file themselves (the synthetic generator): the stamp also as a double in
/// seconds, and tx ty tz qx qy qz qw unnormalised (never a zero quaternion).
struct TumFields {
  std::int64_t t_ns = 0;
  double t_s = 0;
  double v[7] = {0, 0, 0, 0, 0, 0, 1};
  long line = 0;
};

struct TimedPose {
  std::int64_t t_ns = 0;
  Pose pose;  ///< T_w_c
  long line = 0;
};

/// One line of associate.txt; the rgb timestamp orders the lines.
struct TimedAssociation {
  std::int64_t t_rgb_ns = 0, t_depth_ns = 0;
  std::string rgb, depth;  ///< relative to the dataset folder
  long line = 0;
};

struct TimedVec3 {
  std::int64_t t_ns = 0;
  Vec3 v = Vec3::Zero();
  long line = 0;
};

bool parse_tum_list(const std::string& text, const std::string& file, std::vector<TimedPath>& out, Diagnostics& diag);
bool parse_tum_trajectory(const std::string& text, const std::string& file, std::vector<TimedPose>& out,
                          Diagnostics& diag);
bool parse_tum_fields(const std::string& text, const std::string& file, std::vector<TumFields>& out,
                      Diagnostics& diag);
bool parse_tum_vec3(const std::string& text, const std::string& file, std::vector<TimedVec3>& out, Diagnostics& diag);
bool parse_tum_associations(const std::string& text, const std::string& file, std::vector<TimedAssociation>& out,
                            Diagnostics& diag);

/// File readers: false with an error when the file cannot be read.
bool read_tum_list(const std::string& path, std::vector<TimedPath>& out, Diagnostics& diag);
bool read_tum_trajectory(const std::string& path, std::vector<TimedPose>& out, Diagnostics& diag);
bool read_tum_fields(const std::string& path, std::vector<TumFields>& out, Diagnostics& diag);
bool read_tum_vec3(const std::string& path, std::vector<TimedVec3>& out, Diagnostics& diag);
bool read_tum_associations(const std::string& path, std::vector<TimedAssociation>& out, Diagnostics& diag);

/// Pose from TUM fields (tx ty tz qx qy qz qw); the quaternion is normalised.
/// False for a (near-)zero quaternion.
bool pose_from_tum(const double f[7], Pose& out);
/// TUM fields of a pose; the quaternion's sign is chosen with qw >= 0.
void pose_to_tum(const Pose& p, double f[7]);

/// TUM associate.py semantics: every pair (i, j) with |a[i] - (b[j] + offset)|
/// < max_diff is a candidate; candidates are taken greedily by increasing
/// difference (ties: smaller a, then smaller b), each index used at most
/// once; the result is sorted by i. Inputs need not be sorted. Integer ns.
std::vector<std::pair<std::size_t, std::size_t>> associate(const std::vector<std::int64_t>& a,
                                                           const std::vector<std::int64_t>& b,
                                                           std::int64_t max_diff_ns = 20'000'000,
                                                           std::int64_t offset_ns = 0);

/// Index of the element of `sorted` nearest to t with |diff| <= max_diff
/// (ties: the earlier one), or -1.
long nearest_index(const std::vector<std::int64_t>& sorted, std::int64_t t, std::int64_t max_diff_ns);

}  // namespace objslam::io
