#pragma once
// `objslam run`: a dataset folder replayed through the HAL interfaces (the
// same ones a robot uses) into objslam::System, with the run's outputs
// (docs/FORMATS.md) written atomically to OUT, also every
// `checkpoint_frames` frames so that an interrupted run loses nothing that
// was computed before its last checkpoint.
//
// OpenCV-free: images are decoded by an injected ImageLoader (PGM/PPM built
// in; sim/imageio adds PNG/JPEG), visual odometry by an injected
// hal::OdometrySource (platform/opencv). The golden suite runs this on
// aarch64 under qemu.
#include <chrono>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "objslam/core/pipeline/system.hpp"
#include "objslam/hal/hal.hpp"
#include "objslam/io/diag.hpp"
#include "objslam/io/system_rows.hpp"
#include "objslam/sim/dataset.hpp"
#include "objslam/sim/io_names.hpp"
#include "objslam/sim/replay.hpp"

namespace objslam::sim {

/// Where a run takes its odometry from (--odometry gt|file|vo).
enum class OdometryInput {
  kGroundTruth,  ///< gt: the dataset's groundtruth.txt (outputs in its frame)
  kFile,         ///< file: the dataset's odometry.txt
  kVisual,       ///< vo: visual odometry (`external_odometry` must be given)
};
/// "gt", "file" or "vo": the --odometry value of a source (also in summary.json).
const char* odometry_input_name(OdometryInput o);

struct RunOptions {
  OdometryInput odometry = OdometryInput::kFile;
  AssociationMode association = AssociationMode::kFull;
  PriorMode priors = PriorMode::kFull;
  SolveMode solve = SolveMode::kOnline;
  bool depth = true;               ///< false: monocular even when depth exists
  int every = 1;                   ///< use every N-th frame (sparse regime)
  std::string camera;              ///< "" | fr1 | fr2 | fr3 | camera.csv path
  std::string detections;          ///< "" = DIR/detections.csv
  std::string priors_file;         ///< "" = built-in table (COCO-80 + indoor)
  bool gravity_given = false;
  Vec3 gravity_up = Vec3(0, 0, 1);
  /// Odometry noise per frame (standard deviations; the sources give no
  /// covariance): translation (m) and rotation (rad). The odometry factor
  /// between keyframes k frames apart uses sqrt(k) times these.
  double odom_sigma_trans = 0.001;
  double odom_sigma_rot = 0.001;
  /// --odom-sigma given: constant per-frame covariance instead of the core's motion model.
  bool odom_sigma_given = false;
  /// --param KEY=VALUE, applied in order to the core's Params (set_param).
  std::vector<std::pair<std::string, double>> params;
  std::uint64_t seed = 1;
  bool strict = false;             ///< warnings are fatal (non-zero exit)
  int max_frames = 0;              ///< 0: all
  int checkpoint_frames = 200;     ///< periodic atomic output; 0: only at the end
  bool write_history = true;       ///< map_history.csv (for IoU over time)
  double history_period_s = 1.0;
  bool progress = false;           ///< progress bar (stdout is a terminal)
  bool quiet = false;
};

struct RunResult {
  bool ok = false;
  std::string error;
  std::size_t frames = 0, keyframes = 0, landmarks = 0;
  std::vector<std::string> stages;  ///< timing stage names
  std::vector<TimingRow> timing;    ///< per processed frame
  std::vector<TrajectoryRow> trajectory;
  std::vector<MapRow> map;
  SystemCounters counters;
  double box_correlation = 0;       ///< box-error correlation the solver ended with (SolverParams::box_corr_*)
  std::string frame = "odometry";   ///< frame of the outputs: "groundtruth" with --odometry gt
};

/// Runs the pipeline on a dataset folder; writes OUT/{map.csv, trajectory.txt,
/// timing.csv, map.ply, summary.json, map_history.csv}. Returns false (with
/// result->error and Diagnostics) on a fatal problem; outputs written so far
/// stay intact.
bool run_dataset(const std::string& dataset_dir, const std::string& out_dir, const RunOptions& opt,
                 ImageLoader* loader, hal::OdometrySource* external_odometry, Diagnostics& diag,
                 RunResult* result);

/// What a program passes to a run besides the dataset: the decoders and
/// backends that sim/ does not build itself (they need OpenCV or platform/).
struct RunBackends {
  ImageLoader* images = nullptr;            ///< null: binary PGM/PPM only
  hal::OdometrySource* odometry = nullptr;  ///< --odometry vo
  /// Non-null: the frames' detections come from it (colour images are then
  /// loaded), not from the dataset's detections.
  hal::Detector* detector = nullptr;
};

/// run_dataset on a dataset already in memory: a folder (load_dataset) or a
/// bag (sim/rosbag.hpp), through the same frame loop. `source` names the
/// dataset in diagnostics and summary.json.
bool run_loaded(const Dataset& ds, const std::string& source, const std::string& out_dir, const RunOptions& opt,
                const RunBackends& backends, Diagnostics& diag, RunResult* result);

/// "none", "orientation", "size" or "full": the --priors value of a mode.
const char* prior_mode_name(PriorMode m);

// The pieces of a run that a program fed frame by frame (the ROS node,
// apps/ros) uses as they are, so that its frames take the path of
// `objslam run`'s frames: the same configuration, priors and per-frame calls.

/// --priors-table: "" or "coco80" and "indoor" (built in), else a file that
/// must validate completely (its problems in diag). nullptr with *error.
const PriorsTable* load_priors_table(const std::string& file, Diagnostics& diag, std::string* source,
                                     std::string* error);

/// The System's configuration from the run options, --param values applied in
/// order; false with *error on an unknown parameter or a bad value.
bool make_system_config(const RunOptions& opt, bool use_depth, SystemConfig* cfg, std::string* error);

/// What one frame's backends fill, reused from frame to frame (no allocation per frame).
struct FrameBuffers {
  hal::DetectionList dets;
  hal::OdometryMeasurement om;
  hal::ImuSample imu_sample;
};
/// timing.csv's stages of one frame, in ms.
struct FrameTiming {
  double odometry = 0, detection = 0, association = 0, optimisation = 0;
};
/// One frame through the System, as every frame of a run: odometry from
/// `odom` (opt's --odom-sigma as its covariance when given), the
/// accelerometer from `imu` (null: none), detections from `detector` into
/// buf.dets, then track_and_associate() and, when that succeeded, optimize().
/// timing->odometry counts from t0 (the caller's start of the frame, e.g.
/// before its camera read). Returns track_and_associate()'s status.
Status process_frame(System& sys, const RunOptions& opt, const hal::RgbdFrame& frame, hal::OdometrySource& odom,
                     hal::Detector& detector, hal::Imu* imu, FrameBuffers& buf, std::chrono::steady_clock::time_point t0,
                     FrameTiming* timing);

// The command-line options of `objslam run` are apps/commands
// (objslam/apps/commands.hpp: add_run_options).

}  // namespace objslam::sim
