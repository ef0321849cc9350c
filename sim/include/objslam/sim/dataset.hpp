#pragma once
// A dataset folder read into memory (see docs/FORMATS.md for every file).
//
// TUM RGB-D layout:
//   rgb.txt, depth.txt            optional; no depth.txt: monocular run; no
//                                 rgb.txt: frames are the distinct timestamps
//                                 of detections.csv (no images)
//   groundtruth.txt, odometry.txt optional trajectories (T_w_c)
//   accelerometer.txt             optional "timestamp ax ay az"
//   detections.csv, objects.csv, camera.csv
// rgb/depth/groundtruth/odometry are matched to frames with TUM associate.py
// semantics (one-to-one, greedy by time difference, |dt| < 0.02 s);
// a detection goes to the nearest frame within 0.02 s (many per frame).
//
// 3RScan sequence folder (detected by its _info.txt):
//   frame-NNNNNN.color.jpg, frame-NNNNNN.depth.pgm, frame-NNNNNN.pose.txt
//   (4x4 camera-to-world, used as ground truth), _info.txt (m_colorWidth,
//   m_colorHeight, m_depthWidth, m_depthHeight, m_depthShift,
//   m_calibrationColorIntrinsic, m_calibrationDepthIntrinsic). It has no
//   timestamps: frame N is at N * rscan_frame_period (0.1 s by default), and
//   a detections.csv in the folder uses those times.
//
// Problems are collected in Diagnostics: malformed lines are warnings
// (skipped), unreadable required files and "no frames" are errors.
// Dataset::ok = no errors, and with strict, no warnings either.
#include <cstdint>
#include <string>
#include <vector>

#include "objslam/io/detections.hpp"
#include "objslam/io/diag.hpp"
#include "objslam/io/tum.hpp"
#include "objslam/sim/camera.hpp"
#include "objslam/sim/io_names.hpp"
#include "objslam/sim/objects.hpp"

namespace objslam::sim {

struct FrameRecord {
  std::int64_t t_ns = 0;   ///< the frame's time (rgb timestamp, else detection time)
  std::size_t index = 0;   ///< position in Dataset::frames
  std::string rgb;         ///< image path (dataset folder joined); empty: none
  std::string depth;       ///< depth image path; empty: none for this frame
  long rgb_line = 0;       ///< line in rgb.txt (0: not from rgb.txt)
  bool has_groundtruth = false;
  Pose groundtruth;        ///< T_w_c
  bool has_odometry = false;
  Pose odometry;           ///< T_w_c from odometry.txt
  std::vector<DetectionRow> detections;
};

struct Dataset {
  enum class Kind { kTum, k3RScan };
  Kind kind = Kind::kTum;
  std::string dir;
  CameraModel camera;
  bool monocular = true;   ///< no depth images at all
  bool has_images = false; ///< frames carry rgb paths
  std::vector<FrameRecord> frames;     ///< increasing t_ns, distinct
  std::vector<TimedPose> groundtruth;  ///< all of groundtruth.txt (evaluation)
  std::vector<TimedPose> odometry;     ///< all of odometry.txt
  std::vector<TimedVec3> accelerometer;
  std::vector<ObjectRow> objects;
  std::size_t detections_read = 0;       ///< rows accepted from detections.csv
  std::size_t detections_unmatched = 0;  ///< rows with no frame within max_diff
  bool ok = false;
};

struct LoadOptions {
  std::string camera;  ///< "" | fr1 | fr2 | fr3 | path of a camera.csv
  std::int64_t max_diff_ns = 20'000'000;
  bool strict = false;                 ///< warnings make the load fail
  std::vector<std::string> labels;     ///< non-empty: unknown labels reported
  std::string detections = "detections.csv";  ///< relative to dir, or absolute
  bool require_detections = true;      ///< a missing detections file is an error
  std::int64_t rscan_frame_period_ns = 100'000'000;
};

Dataset load_dataset(const std::string& dir, const LoadOptions& options, Diagnostics& diag);

/// Parses 3RScan's _info.txt into a camera model; false with an error.
bool parse_rscan_info(const std::string& text, const std::string& file, CameraModel& out, Diagnostics& diag);
/// Parses a 3RScan frame-N.pose.txt (4 rows of 4 numbers, camera-to-world).
bool parse_rscan_pose(const std::string& text, const std::string& file, Pose& out, Diagnostics& diag);

// The steps of load_dataset's TUM reader, also used by the bag reader
// (sim/rosbag.hpp) so that a bag and the same sequence as a folder become the
// same frames: the same association of depth, ground truth and detections.
// Paths are joined to `dir` (a bag passes "" and its own image keys).

/// One frame per rgb entry, in the list's order (sets has_images).
void add_rgb_frames(Dataset& ds, const std::string& dir, const std::vector<TimedPath>& rgb);
/// One frame per distinct detection timestamp (a sequence without images).
void add_detection_frames(Dataset& ds, const std::vector<DetectionRow>& dets);
/// Depth images to frames (associate.py semantics); a frame left without one
/// is a warning naming `frames_file` and the frame's rgb_line. Sets monocular.
void attach_depth(Dataset& ds, const std::string& dir, const std::vector<TimedPath>& depth,
                  const std::string& frames_file, const LoadOptions& options, Diagnostics& diag);
/// ds.groundtruth (resp. ds.odometry) to frames (associate.py semantics).
void attach_groundtruth(Dataset& ds, const LoadOptions& options);
void attach_odometry(Dataset& ds, const LoadOptions& options);
/// Each detection to the nearest frame within max_diff_ns; the others are
/// warnings naming `file` and the detection's line, and counted.
void attach_detections(Dataset& ds, const std::string& file, const std::vector<DetectionRow>& dets,
                       const LoadOptions& options, Diagnostics& diag);

/// Frame with exactly this timestamp (binary search), or nullptr.
const FrameRecord* find_frame(const Dataset& ds, std::int64_t t_ns);

}  // namespace objslam::sim
