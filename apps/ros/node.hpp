#pragma once
// objslam_ros: the ROS 1 node (docs/ROS.md, "The node"). Topics in, the
// same objslam::System as `objslam run` with the same per-frame call
// (sim::process_frame, sim/runner), markers, keyframe path and TF map->odom
// out; save, finish and reset services.
//
// Threads: roscpp's spinner runs the subscriber callbacks, which only queue
// a message (a mutex held for a push, never a wait), so a slow frame never
// blocks ROS. One worker thread takes the image frames in order; for each it
// waits (at most ~sync_timeout) until its depth, detections, odometry and
// accelerometer have arrived, then runs the frame through the System and
// publishes. When frames come faster than the worker takes them the oldest
// waiting frame is dropped (the map follows the newest) and counted: the
// counters are in every service reply, a warning line when drops happen, the
// summary line at exit and summary.json. The services run on a thread of
// their own, so a save never holds up the callbacks.
//
// Faults: a frame whose stamp repeats the newest frame taken or goes back
// before it is dropped as it arrives and counted (duplicate, out of order),
// never fed to the core. Every ~checkpoint_every keyframes, and at shutdown
// (SIGINT, SIGTERM) before the final solve, the node writes a checkpoint in
// ~out_dir/checkpoint (objslam/apps/checkpoint.hpp, as objslam-live's: a
// journal of the core's inputs, here with the depth images the core saw),
// and its outputs; ~resume:=DIR rebuilds the System from DIR's checkpoint
// and goes on from its last frame.
#include <ros/callback_queue.h>
#include <ros/ros.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <nav_msgs/Odometry.h>
#include <nav_msgs/Path.h>
#include <objslam_msgs/Detection2DArray.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>
#include <std_srvs/Trigger.h>
#include <tf2_msgs/TFMessage.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_broadcaster.h>
#include <tf2_ros/transform_listener.h>

#include "markers.hpp"
#include "objslam/apps/checkpoint.hpp"
#include "objslam/core/pipeline/system.hpp"
#include "objslam/hal/fault_injection.hpp"
#include "objslam/hal/hal.hpp"
#include "objslam/io/writers.hpp"
#include "objslam/sim/replay.hpp"
#include "objslam/sim/runner.hpp"

namespace objslam::ros_node {

/// Where the camera's odometry comes from (~odometry).
enum class OdomInput { kTf, kTopic, kNone };

/// The node's parameters (docs/ROS.md lists them with their defaults).
struct NodeOptions {
  std::string image_topic = "/camera/rgb/image_color";
  std::string depth_topic = "/camera/depth/image";   ///< "" : monocular
  std::string camera_info_topic = "/camera/rgb/camera_info";
  std::string imu_topic = "/imu";                    ///< "" : none
  OdomInput odometry = OdomInput::kTf;
  std::string odom_topic = "/odom";                  ///< nav_msgs/Odometry (~odometry topic)
  std::string odom_frame = "odom";                   ///< TF parent of the camera (~odometry tf)
  std::string camera_frame;                          ///< "" : the images' header.frame_id
  std::string map_frame = "map";
  std::string detections_topic;                      ///< "" : the ONNX detector (~model)
  std::string model, classes;                        ///< ONNX detector: model .onnx and class names
  double score_threshold = 0.25;
  int net_width = 640, net_height = 640;            ///< the model's input size (objslam run --net-size)
  /// ~fault: detector events of hal/fault_injection.hpp's plans (slow:D:MS:
  /// detector call D takes MS ms more, slept for real), to try the node's
  /// handling of a detector slower than the camera.
  hal::FaultPlan fault;
  std::string out_dir = "objslam_ros_out";
  bool save_on_exit = true;
  int queue_size = 2;                 ///< frames waiting for the worker; more are dropped (oldest first)
  double sync_timeout_s = 0.25;       ///< how long a frame waits for its depth, detections, odometry
  double stale_s = 0.5;               ///< a stream silent this long before a frame is not waited for
  double max_dt_s = 0.02;             ///< depth / detections: nearest message within this of the frame
  double odom_max_dt_s = 0.05;        ///< odometry: a transform (TF) or message (topic) within this of the frame
  double stall_after_s = 0.5;         ///< images silent this long (arrival time) count as a camera stall
  int checkpoint_every = 10;          ///< keyframes between checkpoints (objslam-live's default); 0: none
  std::string resume;                 ///< a checkpointed ~out_dir to continue from ("": a new map)
  sim::RunOptions run;                ///< priors, depth, --param values, odometry sigma, seed
};

/// Reads the node's private parameters; false with *error naming the bad one.
bool read_options(const ros::NodeHandle& pnh, NodeOptions* o, std::string* error);

/// What the node counts (docs/ROS.md, "Counters").
struct NodeCounters {
  std::uint64_t frames_received = 0;
  std::uint64_t frames_processed = 0;
  std::uint64_t frames_dropped = 0;        ///< queue full: processing slower than input
  std::uint64_t frames_duplicate = 0;      ///< stamp equal to the newest frame's: dropped as it arrives
  std::uint64_t frames_out_of_order = 0;   ///< stamp older than the newest frame's: dropped as it arrives
  std::uint64_t frames_seq_gaps = 0;       ///< header.seq jumped: frames lost before the node
  std::uint64_t camera_stalls = 0;         ///< images silent > stall_after, then back
  std::uint64_t frames_before_camera_info = 0;
  std::uint64_t frames_bad_image = 0;      ///< undecodable colour image: skipped
  std::uint64_t frames_without_depth = 0;  ///< depth topic on, no depth within max_dt
  std::uint64_t frames_without_detections = 0;  ///< detections topic on, none within max_dt
  std::uint64_t frames_without_odometry = 0;    ///< odometry stale or missing (the core holds the pose)
  std::uint64_t sync_timeouts = 0;         ///< frames that waited the whole sync_timeout
  std::uint64_t detections_invalid = 0;    ///< refused by io::validate_detection
  std::uint64_t camera_info_changed = 0;   ///< later camera_info with other intrinsics (ignored)
  std::uint64_t resets = 0;
  std::uint64_t landmarks_deleted = 0;     ///< DELETE markers sent (merged or pruned landmarks)
  std::uint64_t signals = 0;               ///< shutdowns by SIGINT or SIGTERM
  std::uint64_t checkpoints = 0;
  std::uint64_t resumes = 0;
  double frame_ms_sum = 0, frame_ms_max = 0;  ///< worker time per processed frame
};

class Node {
 public:
  Node(const ros::NodeHandle& nh, const ros::NodeHandle& pnh, NodeOptions options);
  ~Node();
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  /// Loads the detector, subscribes, advertises, starts the worker; false with *error.
  bool start(std::string* error);
  /// Stops the worker after its current frame (frames still queued are counted as dropped).
  void stop();
  /// The final solve (System::finish, as at the end of `objslam run`), markers
  /// and path published, map.csv, map.ply, trajectory.txt and summary.json
  /// written to out_dir.
  bool finish_and_save(std::string* message);
  /// A checkpoint now (at shutdown, before finish_and_save): false with *message.
  bool checkpoint_now(std::string* message);
  /// Counted once: the shutdown came from SIGINT or SIGTERM.
  void note_signal();
  NodeCounters counters() const;
  /// One line: frames received, processed, dropped and the other counters.
  std::string summary_line() const;

 private:
  void on_image(const sensor_msgs::ImageConstPtr& msg);
  void on_depth(const sensor_msgs::ImageConstPtr& msg);
  void on_camera_info(const sensor_msgs::CameraInfoConstPtr& msg);
  void on_imu(const sensor_msgs::ImuConstPtr& msg);
  void on_odometry(const nav_msgs::OdometryConstPtr& msg);
  void on_detections(const objslam_msgs::Detection2DArrayConstPtr& msg);
  void on_tf(const tf2_msgs::TFMessageConstPtr& msg);
  bool on_save(std_srvs::Trigger::Request& req, std_srvs::Trigger::Response& res);
  bool on_finish(std_srvs::Trigger::Request& req, std_srvs::Trigger::Response& res);
  bool on_reset(std_srvs::Trigger::Request& req, std_srvs::Trigger::Response& res);

  /// What a frame takes from the other streams.
  struct FrameInputs {
    sensor_msgs::ImageConstPtr depth;
    objslam_msgs::Detection2DArrayConstPtr detections;
    bool have_imu = false;
    hal::ImuSample imu;
    Intrinsics K;
  };
  void worker();
  void process(const sensor_msgs::ImageConstPtr& img);
  bool take_inputs(std::int64_t t_ns, const std::string& camera_frame, std::chrono::steady_clock::time_point t0,
                   FrameInputs* in);
  bool decode_images(const sensor_msgs::Image& img, const sensor_msgs::ImageConstPtr& depth_msg,
                     sim::ColourImage& colour, sim::DepthImage& depth, hal::RgbdFrame& frame);
  std::uint64_t take_topic_detections(const objslam_msgs::Detection2DArrayConstPtr& msg, std::int64_t t_ns);
  bool inputs_ready(std::int64_t t_ns, const std::string& camera_frame, bool first) const;
  bool odometry_pose(std::int64_t t_ns, const std::string& camera_frame, Pose* T_odom_cam);
  bool init_system(std::string* error);
  void publish(std::int64_t t_ns, bool have_odom, const Pose& T_odom_cam);
  bool write_outputs(std::string* message);
  bool checkpoint(std::string* message);
  bool resume(std::string* error);
  /// One frame through the System (sys_mu_ held): objslam run's per-frame
  /// path, then the keyframe path, the trajectory and the journal.
  Status feed(const hal::RgbdFrame& frame, bool odom_valid, const Pose& T_odom_cam, bool have_imu,
              const hal::ImuSample& imu, hal::Detector& detector, std::chrono::steady_clock::time_point t0);

  ros::NodeHandle nh_, pnh_;
  NodeOptions opt_;
  std::unique_ptr<hal::Detector> onnx_;
  std::unique_ptr<hal::Detector> topic_det_;  ///< the frame's detections from the topic (worker only)
  std::unique_ptr<hal::FaultyDetector> faulty_det_;  ///< with ~fault, around onnx_ or topic_det_
  hal::Detector* detector_ = nullptr;         ///< what the frames use: one of the three
  std::unique_ptr<tf2_ros::Buffer> tf_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  tf2_ros::TransformBroadcaster tf_broadcaster_;
  std::vector<ros::Subscriber> subs_;
  ros::Publisher markers_pub_, path_pub_;
  ros::CallbackQueue service_queue_;
  std::unique_ptr<ros::AsyncSpinner> service_spinner_;
  std::vector<ros::ServiceServer> services_;

  // Inputs, guarded by in_mu_ (callbacks push, the worker takes).
  mutable std::mutex in_mu_;
  std::condition_variable in_cv_;
  bool stop_ = false;
  std::deque<sensor_msgs::ImageConstPtr> frames_;
  std::deque<sensor_msgs::ImageConstPtr> depth_;
  std::deque<objslam_msgs::Detection2DArrayConstPtr> detections_;
  std::deque<nav_msgs::OdometryConstPtr> odom_;
  std::deque<hal::ImuSample> imu_;
  struct Newest {  ///< newest stamp received per stream (ns), -1: none yet
    std::int64_t depth = -1, detections = -1, imu = -1, odom = -1;
  };
  Newest newest_;
  std::map<std::string, std::deque<std::int64_t>> tf_stamps_;  ///< /tf stamps per child frame
  bool have_K_ = false;
  Intrinsics K_;
  bool have_arrival_ = false;
  std::chrono::steady_clock::time_point last_arrival_;
  bool have_newest_image_ = false;
  std::int64_t newest_image_t_ = 0;  ///< the newest frame taken (queued): older or equal ones are dropped
  bool have_seq_ = false;
  std::uint32_t last_seq_ = 0;
  NodeCounters counters_;  // also in_mu_

  // The core and what is published from it, guarded by sys_mu_.
  std::mutex sys_mu_;
  std::unique_ptr<System> sys_;
  bool sys_ready_ = false;
  bool finished_ = false;  ///< System::finish ran and no frame came after it
  std::string priors_source_;
  sim::FrameBuffers buffers_;
  MarkerBuilder markers_;
  struct Keyframe {
    std::int64_t id = -1, t_ns = 0;
    Pose T_w_c;
  };
  std::vector<Keyframe> keyframes_;
  std::vector<io::TrajectoryRow> trajectory_;  ///< every processed frame with a pose of its own (as objslam-live's)
  checkpoint::Journal journal_{""};            ///< in out_dir/checkpoint
  std::uint64_t frames_replayed_ = 0;          ///< by ~resume
  std::uint64_t deleted_before_ = 0;           ///< landmarks_deleted of the run a resume continues
  // The previous frame's stamp, guarded by in_mu_ (the worker checks it when it takes a frame).
  bool have_prev_t_ = false;
  std::int64_t prev_t_ = 0;
  bool processed_any_ = false;

  std::thread worker_;
  std::atomic<bool> running_{false};
};

}  // namespace objslam::ros_node
