#pragma once
// Output files of a run (all written atomically, see atomic_file.hpp), from
// plain structs so that writers do not depend on the core's map types.
//
//   map.csv          id,label,cx,cy,cz,ax,ay,az,qw,qx,qy,qz,observations[,instance]
//                    centre (world), semi-axes a, rotation world<-quadric with
//                    qw >= 0; all reals %.6f; `instance` only when some row has
//                    instance >= 0. Rows in the given order.
//   trajectory.txt   TUM: "timestamp tx ty tz qx qy qz qw", timestamp with 6
//                    decimals (exact from ns), pose values %.6f, qw >= 0.
//   timing.csv       timestamp,<stage>...,total  per frame, ms with %.3f.
//   map.ply          ASCII PLY: one UV-sphere ellipsoid mesh per row,
//                    vertex colour = label_colour(label).
//   summary.json     a flat-or-nested JSON object built with JsonObject.
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "objslam/core/geometry/se3.hpp"
#include "objslam/io/diag.hpp"

namespace objslam::io {

struct MapRow {
  std::uint32_t id = 0;
  std::string label;
  Vec3 c = Vec3::Zero();  ///< centre in world
  Vec3 a = Vec3::Ones();  ///< semi-axes
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();  ///< world<-quadric
  int observations = 0;
  int instance = -1;      ///< ground-truth identity when known
  bool box = false;       ///< a box-shaped landmark (QuadricShape::kBox): a are half-extents
  /// Its estimate is constrained by its views (LandmarkInfo::constrained): 1 yes, 0 no (an
  /// estimate to be read as uncertain), -1 not known (no column).
  int constrained = -1;
};

struct TrajectoryRow {
  std::int64_t t_ns = 0;
  Pose T_w_c;
};

struct TimingRow {
  std::int64_t t_ns = 0;
  std::vector<double> ms;  ///< one per stage, same order as the stage names
};

/// A trajectory bounded to max_rows (>= 2) in memory, as the live programs
/// keep it: when it holds max_rows, every second row (from the first) is
/// dropped. True when it dropped them.
bool thin_if_full(std::vector<TrajectoryRow>* rows, std::size_t max_rows);

std::string map_csv_text(const std::vector<MapRow>& rows);
std::string trajectory_text(const std::vector<TrajectoryRow>& rows);
/// Adds a `total` column (sum of the stages) at the end.
std::string timing_csv_text(const std::vector<std::string>& stages, const std::vector<TimingRow>& rows);
/// rings x segments vertices per ellipsoid (at least 3 x 3).
std::string map_ply_text(const std::vector<MapRow>& rows, int rings = 10, int segments = 20);

/// Atomic writes of the texts above (atomic_file.hpp); false, with an error
/// naming the path in diag, on failure.
bool write_map_csv(const std::string& path, const std::vector<MapRow>& rows, Diagnostics& diag);
bool write_trajectory(const std::string& path, const std::vector<TrajectoryRow>& rows, Diagnostics& diag);
bool write_timing_csv(const std::string& path, const std::vector<std::string>& stages,
                      const std::vector<TimingRow>& rows, Diagnostics& diag);
bool write_map_ply(const std::string& path, const std::vector<MapRow>& rows, Diagnostics& diag);

/// Deterministic RGB colour of a class label (FNV-1a hash -> hue, fixed
/// saturation/value), identical on every platform.
std::array<std::uint8_t, 3> label_colour(const std::string& label);

/// A JSON object with keys in insertion order. Reals are printed %.9g
/// (non-finite reals become null); strings are escaped.
class JsonObject {
 public:
  JsonObject& add(const std::string& key, double v);
  JsonObject& add(const std::string& key, std::int64_t v);
  JsonObject& add(const std::string& key, int v) { return add(key, static_cast<std::int64_t>(v)); }
  JsonObject& add(const std::string& key, std::size_t v) { return add(key, static_cast<std::int64_t>(v)); }
  JsonObject& add(const std::string& key, bool v);
  JsonObject& add(const std::string& key, const std::string& v);
  JsonObject& add(const std::string& key, const char* v) { return add(key, std::string(v)); }
  JsonObject& add(const std::string& key, const JsonObject& v);
  JsonObject& add(const std::string& key, const std::vector<double>& v);
  JsonObject& add(const std::string& key, const std::vector<std::string>& v);
  /// Pretty-printed (2-space indent), ending with a newline at top level.
  std::string str(int indent = 0) const;

 private:
  std::vector<std::pair<std::string, std::string>> items_;  ///< key, encoded value
  std::vector<std::pair<std::string, JsonObject>> nested_;  // kept for str(indent)
  std::vector<int> kind_;                                   ///< 0 scalar, k+1 nested_[k]
};
std::string json_escape(const std::string& s);

bool write_summary_json(const std::string& path, const JsonObject& summary, Diagnostics& diag);

}  // namespace objslam::io
