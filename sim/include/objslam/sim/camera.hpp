#pragma once
// Camera model of a dataset: pinhole intrinsics + image size + depth scale.
//   camera.csv: header fx,fy,cx,cy,width,height,depth_scale and one row;
//   depth_scale = raw depth units per metre (5000 for TUM, 1000 for 3RScan).
// Presets fr1/fr2/fr3 are the TUM RGB-D calibrations (ROS default for fr3,
// which has no distortion; fr1/fr2 are the published pinhole parameters).
#include <string>

#include "objslam/core/types.hpp"
#include "objslam/io/diag.hpp"
#include "objslam/sim/io_names.hpp"

namespace objslam::sim {

struct CameraModel {
  Intrinsics K;              ///< colour camera (and registered depth)
  double depth_scale = 5000; ///< raw depth units per metre
  /// Depth intrinsics when depth is not registered to colour (3RScan);
  /// width == 0 means depth uses K (the TUM case).
  Intrinsics depth_K;
  std::string source;        ///< "camera.csv", "preset fr3", ... (for summaries)
  bool valid() const { return K.fx > 0 && K.fy > 0 && K.width > 0 && K.height > 0 && depth_scale > 0; }
  /// Size a depth image must have.
  int depth_width() const { return depth_K.width > 0 ? depth_K.width : K.width; }
  int depth_height() const { return depth_K.width > 0 ? depth_K.height : K.height; }
};

/// "fr1", "fr2", "fr3" (also "freiburg1", ...). False for anything else.
bool camera_preset(const std::string& name, CameraModel& out);
/// Preset from a folder name containing "freiburgN" (rgbd_dataset_freiburg3_cabinet).
bool camera_preset_from_folder(const std::string& dir, CameraModel& out);

bool parse_camera_csv(const std::string& text, const std::string& file, CameraModel& out, Diagnostics& diag);
bool read_camera_csv(const std::string& path, CameraModel& out, Diagnostics& diag);
/// camera.csv text for `cam` (%.6f fields, depth_scale %.6g).
std::string camera_csv_text(const CameraModel& cam);

/// Resolution order of a TUM folder: `option` (fr1|fr2|fr3|FILE) if given,
/// else dir/camera.csv, else the folder name. False (error) if none applies.
bool resolve_camera(const std::string& dir, const std::string& option, CameraModel& out, Diagnostics& diag);

}  // namespace objslam::sim
