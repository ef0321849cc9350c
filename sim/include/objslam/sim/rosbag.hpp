#pragma once
// ROS 1 bags of TUM RGB-D sequences (sim/rosbag, built when Debian's
// librosbag-dev and the message headers are installed; no ROS type appears in
// this header, so its users need no ROS include paths).
//
// Reading (`objslam run --bag FILE.bag`): a bag as TUM publishes it becomes a
// Dataset, the same frames a folder of the same sequence gives (the steps of
// load_dataset's TUM reader, dataset.hpp):
//   rgb          sensor_msgs/Image (rgb8, bgr8 or mono8); the frames, at header.stamp
//   depth        sensor_msgs/Image, 32FC1 metres (TUM) or 16UC1 millimetres;
//                associated to frames as depth.txt is
//   camera_info  sensor_msgs/CameraInfo: K and image size from the first message
//                (unless `camera` names a preset or camera.csv)
//   tf           tf/tfMessage or tf2_msgs/TFMessage: the ground truth is the
//                pose of the rgb images' frame_id composed through the /tf chain
//                from `world_frame`, one pose per message of the chain's first
//                link (the motion capture, world -> ...); every other link is
//                taken at its latest stamp at or before that time (its first
//                when none is earlier, as for a static transform published after)
//   imu          sensor_msgs/Imu: linear_acceleration as accelerometer.txt
// Frame names are compared without a leading '/' (tf2's rule; TUM's bags
// write "/world"). Detections are not in a TUM bag: they come from a
// detections.csv (matched to frames by time as in a folder) or from a
// program's detector (RunBackends::detector).
//
// Depth is held as 16-bit raw units with depth_scale 5000 per metre (TUM's
// folder convention): 32FC1 metres m become lround(m * 5000) (0 for NaN, <= 0
// or beyond 65535 units, i.e. 13.1 m), 16UC1 millimetres mm become 5 * mm.
// A folder's 16-bit depth written as float metres (write_tum_bag) reads back
// as the same integers, so a bag and its folder give bit-identical runs.
//
// Problems are Diagnostics naming the bag, with the topic, the message's
// 1-based index on its topic and its stamp where a message is at fault
// ("x.bag: error: /camera/rgb/image_color message 12 (t=1305031102.175304):
// ..."); a bag that rosbag cannot open (truncated, not a bag, unindexed) is an
// error, never an exception or a crash. Errors: no rgb messages, no usable
// camera_info, a topic of the wrong type, stamps not increasing on a topic,
// a /tf chain that does not reach world_frame when ground truth is required.
// Images are decoded from the bag when a frame is replayed (not held in memory).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "objslam/io/diag.hpp"
#include "objslam/io/tum.hpp"
#include "objslam/sim/dataset.hpp"
#include "objslam/sim/io_names.hpp"
#include "objslam/sim/replay.hpp"

namespace objslam::sim {

/// The topics and frames of a TUM RGB-D bag (its names as published).
struct BagTopics {
  std::string rgb = "/camera/rgb/image_color";
  std::string depth = "/camera/depth/image";
  std::string camera_info = "/camera/rgb/camera_info";
  std::string tf = "/tf";
  std::string imu = "/imu";
  std::string world_frame = "world";
};

struct BagReadOptions {
  BagTopics topics;
  std::string camera;       ///< "" = camera_info; fr1|fr2|fr3|camera.csv path overrides it
  std::string detections;   ///< detections.csv path; "" = none (a detector is given)
  bool require_groundtruth = false;  ///< a /tf chain to world_frame must exist
  bool strict = false;      ///< warnings make the read fail
  std::int64_t max_diff_ns = 20'000'000;
  std::vector<std::string> labels;  ///< non-empty: unknown detection labels reported
};

/// An open bag read into a Dataset whose frames' image paths are keys into
/// the bag ("FILE.bag:/camera/rgb/image_color#12"), decoded by images().
class BagDataset {
 public:
  BagDataset();
  ~BagDataset();
  BagDataset(const BagDataset&) = delete;
  BagDataset& operator=(const BagDataset&) = delete;

  /// Reads the bag's index and every message but the images; false with
  /// errors in diag (the dataset is then not usable).
  bool open(const std::string& path, const BagReadOptions& options, Diagnostics& diag);
  const Dataset& dataset() const { return ds_; }
  /// Decodes the frames' images from the bag; valid while this object lives.
  ImageLoader& images();

  struct Impl;  ///< the open bag and its image messages (defined with the reader)

 private:
  std::unique_ptr<Impl> impl_;
  Dataset ds_;
};

/// One transform of /tf: T_parent_child at t_ns as TUM fields (tx ty tz qx qy qz qw).
struct TfSample {
  std::int64_t t_ns = 0;
  std::string parent, child;  ///< without a leading '/'
  double f[7] = {0, 0, 0, 0, 0, 0, 1};
  std::size_t message = 0;    ///< 1-based index of its /tf message
};

/// The poses T_world_target through the chain of `samples` (in bag order),
/// one per sample of the chain's first link (see the header comment). False
/// with an error naming `file` when the chain does not reach `world`.
bool compose_tf_chain(const std::vector<TfSample>& samples, const std::string& world, const std::string& target,
                      const std::string& file, std::vector<TimedPose>& out, Diagnostics& diag);

/// Writes a TUM dataset folder as a TUM-like bag: its rgb.txt and depth.txt
/// images (rgb8; depth as 32FC1 metres, 0 as NaN), a camera_info per rgb
/// image (from the folder's camera), groundtruth.txt as /tf (tf/tfMessage, as TUM) world ->
/// openni_camera plus a static identity openni_camera ->
/// openni_rgb_optical_frame (the images' frame_id), accelerometer.txt as /imu.
/// The numbers are the folder's as parsed, so reading the bag back gives the
/// folder's frames bit for bit. Detections stay in the folder's detections.csv.
/// Images are read with `loader` (PNG needs sim/imageio's). False with errors.
bool write_tum_bag(const std::string& dataset_dir, const std::string& bag_path, ImageLoader& loader,
                   Diagnostics& diag);

}  // namespace objslam::sim
