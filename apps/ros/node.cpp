#include "node.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <visualization_msgs/MarkerArray.h>

#include "objslam/core/frontend/priors.hpp"
#include "objslam/io/detections.hpp"
#include "objslam/io/system_rows.hpp"
#include "objslam/io/tum.hpp"
#include "objslam/io/writers.hpp"
#include "objslam/platform/onnx_detector.hpp"
#include "objslam/sim/rosbag_image.hpp"

namespace objslam::ros_node {
namespace {

using Clock = std::chrono::steady_clock;

std::int64_t stamp_ns(const ros::Time& t) {
  return static_cast<std::int64_t>(t.sec) * 1'000'000'000 + static_cast<std::int64_t>(t.nsec);
}
ros::Time to_stamp(std::int64_t t_ns) {
  ros::Time t;
  t.sec = static_cast<std::uint32_t>(t_ns / 1'000'000'000);
  t.nsec = static_cast<std::uint32_t>(t_ns % 1'000'000'000);
  return t;
}

/// tf2 refuses frame names with a leading '/' (TUM's bags write "/world").
std::string strip_slash(const std::string& f) {
  std::size_t i = 0;
  while (i < f.size() && f[i] == '/') ++i;
  return f.substr(i);
}

/// A pose from a ROS translation and quaternion, through the TUM-fields
/// conversion every reader of the project uses (io/tum.hpp), so that the same
/// numbers give the same Pose bit for bit as `objslam run` on the bag.
bool pose_from_ros(double tx, double ty, double tz, double qx, double qy, double qz, double qw, Pose* out) {
  const double f[7] = {tx, ty, tz, qx, qy, qz, qw};
  return io::pose_from_tum(f, *out);
}

geometry_msgs::Pose to_ros_pose(const Pose& p) {
  Eigen::Quaterniond q(p.R);
  q.normalize();
  geometry_msgs::Pose m;
  m.position.x = p.t.x();
  m.position.y = p.t.y();
  m.position.z = p.t.z();
  m.orientation.w = q.w();
  m.orientation.x = q.x();
  m.orientation.y = q.y();
  m.orientation.z = q.z();
  return m;
}

/// The index of the message nearest to t_ns within max_dt, or -1.
template <class Deque>
long nearest(const Deque& d, std::int64_t t_ns, std::int64_t max_dt_ns) {
  long best = -1;
  std::int64_t best_dt = max_dt_ns;
  for (std::size_t i = 0; i < d.size(); ++i) {
    const std::int64_t dt = std::llabs(stamp_ns(d[i]->header.stamp) - t_ns);
    if (dt < best_dt) {  // strictly: ties go to the earlier message, as TUM's associate does
      best_dt = dt;
      best = static_cast<long>(i);
    }
  }
  return best;
}

// The per-frame inputs the worker gathered, in front of the System as the
// HAL interfaces the runner's backends implement (sim::process_frame takes
// those): the frame's odometry, detections and accelerometer sample.
class FrameOdometry final : public hal::OdometrySource {
 public:
  bool valid = false;
  Pose T_odom_cam;
  bool update(const hal::RgbdFrame& frame, hal::OdometryMeasurement& out) override {
    out = hal::OdometryMeasurement{};
    out.kind = hal::OdometryMeasurement::Kind::kAbsolute;
    out.t_ns = frame.t_ns;
    if (!valid) return false;
    out.pose = T_odom_cam;
    out.valid = true;
    return true;
  }
  const char* name() const override { return "ros-odometry"; }
};

class FrameDetections final : public hal::Detector {
 public:
  std::vector<Detection> dets;
  std::uint64_t refused = 0;
  bool detect(const hal::RgbdFrame&, hal::DetectionList& out) override {
    out.clear();
    for (const Detection& d : dets)
      if (!out.push_back(d)) ++refused;
    return true;
  }
  const char* name() const override { return "ros-detections-topic"; }
};

class FrameImu final : public hal::Imu {
 public:
  bool have = false;
  hal::ImuSample sample;
  bool read(std::int64_t, hal::ImuSample& out) override {
    if (!have) return false;
    out = sample;
    return true;
  }
  const char* name() const override { return "ros-imu"; }
};

bool make_dirs(const std::string& d) {
  std::error_code ec;
  std::filesystem::create_directories(d, ec);
  return std::filesystem::is_directory(d, ec);
}

bool parse_prior_mode(const std::string& s, PriorMode* m) {
  if (s == "full") *m = PriorMode::kFull;
  else if (s == "none") *m = PriorMode::kNone;
  else if (s == "size") *m = PriorMode::kSize;
  else if (s == "orientation") *m = PriorMode::kOrientation;
  else return false;
  return true;
}

/// The node's counters by name: summary.json's "counters", a checkpoint's counts.
using CounterField = checkpoint::CounterField<NodeCounters>;
constexpr CounterField kCounters[] = {
    {"frames_received", &NodeCounters::frames_received},
    {"frames_processed", &NodeCounters::frames_processed},
    {"frames_dropped", &NodeCounters::frames_dropped},
    {"frames_lost_before_node", &NodeCounters::frames_seq_gaps},
    {"camera_stalls", &NodeCounters::camera_stalls},
    {"frames_duplicate", &NodeCounters::frames_duplicate},
    {"frames_out_of_order", &NodeCounters::frames_out_of_order},
    {"frames_before_camera_info", &NodeCounters::frames_before_camera_info},
    {"frames_bad_image", &NodeCounters::frames_bad_image},
    {"frames_without_depth", &NodeCounters::frames_without_depth},
    {"frames_without_detections", &NodeCounters::frames_without_detections},
    {"frames_without_odometry", &NodeCounters::frames_without_odometry},
    {"sync_timeouts", &NodeCounters::sync_timeouts},
    {"detections_invalid", &NodeCounters::detections_invalid},
    {"camera_info_changed", &NodeCounters::camera_info_changed},
    {"landmarks_deleted", &NodeCounters::landmarks_deleted},
    {"resets", &NodeCounters::resets},
    {"signals", &NodeCounters::signals},
    {"checkpoints", &NodeCounters::checkpoints},
    {"resumes", &NodeCounters::resumes},
};

constexpr const char* kProgram = "objslam_ros";
/// A checkpoint also after this many frames without the keyframes that would
/// trigger one (a held camera makes few), bounding the journal (and its depth
/// images) held in memory.
constexpr std::uint64_t kMaxPendingFrames = 300;
/// trajectory.txt's rows at most (objslam-live's --max-trajectory default: an hour at 30 Hz).
constexpr std::size_t kMaxTrajectory = 100000;

}  // namespace

bool read_options(const ros::NodeHandle& pnh, NodeOptions* o, std::string* error) {
  pnh.param<std::string>("image_topic", o->image_topic, o->image_topic);
  pnh.param<std::string>("depth_topic", o->depth_topic, o->depth_topic);
  pnh.param<std::string>("camera_info_topic", o->camera_info_topic, o->camera_info_topic);
  pnh.param<std::string>("imu_topic", o->imu_topic, o->imu_topic);
  std::string odom = "tf";
  pnh.param<std::string>("odometry", odom, odom);
  if (odom == "tf") o->odometry = OdomInput::kTf;
  else if (odom == "topic") o->odometry = OdomInput::kTopic;
  else if (odom == "none") o->odometry = OdomInput::kNone;
  else return *error = "~odometry must be tf, topic or none (got '" + odom + "')", false;
  pnh.param<std::string>("odom_topic", o->odom_topic, o->odom_topic);
  pnh.param<std::string>("odom_frame", o->odom_frame, o->odom_frame);
  pnh.param<std::string>("camera_frame", o->camera_frame, o->camera_frame);
  pnh.param<std::string>("map_frame", o->map_frame, o->map_frame);
  o->odom_frame = strip_slash(o->odom_frame);
  o->camera_frame = strip_slash(o->camera_frame);
  o->map_frame = strip_slash(o->map_frame);
  if (o->map_frame.empty()) return *error = "~map_frame must not be empty", false;
  if (o->odometry == OdomInput::kTf && o->odom_frame.empty()) return *error = "~odom_frame must not be empty", false;
  pnh.param<std::string>("detections_topic", o->detections_topic, o->detections_topic);
  pnh.param<std::string>("model", o->model, o->model);
  pnh.param<std::string>("classes", o->classes, o->classes);
  pnh.param("score_threshold", o->score_threshold, o->score_threshold);
  pnh.param("net_width", o->net_width, o->net_width);
  pnh.param("net_height", o->net_height, o->net_height);
  if (o->net_width < 1 || o->net_height < 1 || o->net_width > 8192 || o->net_height > 8192)
    return *error = "~net_width and ~net_height must be 1..8192 pixels", false;
  if (o->detections_topic.empty() && o->model.empty())
    return *error = "no detections: give ~model (an ONNX detector, with ~classes) or ~detections_topic "
                    "(objslam_msgs/Detection2DArray)", false;
  if (!o->detections_topic.empty() && !o->model.empty())
    return *error = "give ~model or ~detections_topic, not both", false;
  std::string fault;
  pnh.param<std::string>("fault", fault, fault);
  std::string why;
  if (!hal::parse_fault_plan(fault, &o->fault, &why)) return *error = "~fault: " + why, false;
  for (const auto& ev : o->fault.events)
    if (ev.kind != hal::FaultEvent::Kind::kSlow)
      return *error = "~fault: the node injects detector delays only (slow:D:MS); a camera's or odometry's faults "
                      "come from its topics",
             false;
  pnh.param<std::string>("out_dir", o->out_dir, o->out_dir);
  pnh.param("checkpoint_every", o->checkpoint_every, o->checkpoint_every);
  if (o->checkpoint_every < 0) return *error = "~checkpoint_every must be >= 0 (0: no checkpoints)", false;
  pnh.param<std::string>("resume", o->resume, o->resume);
  if (!o->resume.empty()) {
    // A resumed node continues in the folder it resumes (as objslam-live --resume DIR).
    if (pnh.hasParam("out_dir") && o->out_dir != o->resume)
      return *error = "~resume DIR continues in DIR: ~out_dir must be DIR or unset", false;
    o->out_dir = o->resume;
  }
  pnh.param("save_on_exit", o->save_on_exit, o->save_on_exit);
  pnh.param("queue_size", o->queue_size, o->queue_size);
  if (o->queue_size < 1) return *error = "~queue_size must be at least 1", false;
  pnh.param("sync_timeout", o->sync_timeout_s, o->sync_timeout_s);
  pnh.param("stale_after", o->stale_s, o->stale_s);
  pnh.param("max_dt", o->max_dt_s, o->max_dt_s);
  pnh.param("odom_max_dt", o->odom_max_dt_s, o->odom_max_dt_s);
  pnh.param("stall_after", o->stall_after_s, o->stall_after_s);
  for (const double v : {o->sync_timeout_s, o->stale_s, o->max_dt_s, o->odom_max_dt_s, o->stall_after_s})
    if (!(v >= 0 && v < 60))
      return *error = "~sync_timeout, ~stale_after, ~max_dt, ~odom_max_dt and ~stall_after are seconds in [0, 60)", false;

  sim::RunOptions& r = o->run;
  std::string priors = "full";
  pnh.param<std::string>("priors", priors, priors);
  if (!parse_prior_mode(priors, &r.priors)) return *error = "~priors must be full, none, size or orientation", false;
  pnh.param<std::string>("priors_table", r.priors_file, r.priors_file);
  pnh.param("depth", r.depth, r.depth);
  int seed = static_cast<int>(r.seed);
  pnh.param("seed", seed, seed);
  r.seed = static_cast<std::uint64_t>(seed);
  if (pnh.hasParam("odom_sigma_trans") || pnh.hasParam("odom_sigma_rot")) {
    r.odom_sigma_given = true;
    pnh.param("odom_sigma_trans", r.odom_sigma_trans, r.odom_sigma_trans);
    pnh.param("odom_sigma_rot", r.odom_sigma_rot, r.odom_sigma_rot);
    if (!(r.odom_sigma_trans > 0) || !(r.odom_sigma_rot > 0)) return *error = "~odom_sigma_* must be positive", false;
  }
  // ~params: "KEY=VALUE KEY=VALUE", objslam run's --param values, in order.
  std::string params;
  pnh.param<std::string>("params", params, params);
  std::stringstream ss(params);
  std::string kv;
  while (ss >> kv) {
    const std::size_t eq = kv.find('=');
    char* end = nullptr;
    const double v = eq == std::string::npos ? 0 : std::strtod(kv.c_str() + eq + 1, &end);
    if (eq == std::string::npos || eq == 0 || end == kv.c_str() + eq + 1 || *end != '\0' || !std::isfinite(v))
      return *error = "~params: '" + kv + "' is not KEY=VALUE with a number", false;
    r.params.emplace_back(kv.substr(0, eq), v);
  }
  // A --param name or value the core refuses is an error now, not at the first frame.
  SystemConfig cfg;
  if (!sim::make_system_config(r, r.depth, &cfg, error)) {
    *error = "~params: " + *error;
    return false;
  }
  return true;
}

Node::Node(const ros::NodeHandle& nh, const ros::NodeHandle& pnh, NodeOptions options)
    : nh_(nh), pnh_(pnh), opt_(std::move(options)) {}

Node::~Node() { stop(); }

bool Node::start(std::string* error) {
  if (opt_.detections_topic.empty()) {
    platform::OnnxDetectorOptions d;
    d.model_path = opt_.model;
    d.classes_path = opt_.classes;
    d.decode.score_threshold = static_cast<float>(opt_.score_threshold);
    d.net_width = opt_.net_width;
    d.net_height = opt_.net_height;
    auto det = std::make_unique<platform::OnnxDetector>(d);
    io::Diagnostics diag;
    if (!det->load(diag)) {
      std::string all;
      for (const auto& item : diag.items()) all += (all.empty() ? "" : "; ") + item.str();
      *error = "cannot load the detector: " + all;
      return false;
    }
    onnx_ = std::move(det);
  }
  topic_det_ = std::make_unique<FrameDetections>();
  detector_ = onnx_ ? onnx_.get() : topic_det_.get();
  if (!opt_.fault.empty()) {
    faulty_det_ = std::make_unique<hal::FaultyDetector>(*detector_, opt_.fault);
    detector_ = faulty_det_.get();
  }
  {
    // The priors table is checked before the first frame: a bad file is an error now.
    io::Diagnostics diag;
    std::string src, err;
    if (!sim::load_priors_table(opt_.run.priors_file, diag, &src, &err)) {
      for (const auto& item : diag.items()) err += "; " + item.str();
      *error = err;
      return false;
    }
  }
  if (!make_dirs(opt_.out_dir)) {
    *error = "cannot create ~out_dir " + opt_.out_dir;
    return false;
  }
  journal_ = checkpoint::Journal(opt_.out_dir + "/checkpoint");
  // Before any subscription: the replayed map stands before the first new frame.
  if (!opt_.resume.empty() && !resume(error)) return false;
  tf_ = std::make_unique<tf2_ros::Buffer>(ros::Duration(30.0));
  tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_, nh_);

  // Deep roscpp queues: the callbacks only push, so roscpp never has to drop
  // a message silently; the node's own queue (counted) is where frames go.
  subs_.push_back(nh_.subscribe(opt_.image_topic, 30, &Node::on_image, this, ros::TransportHints().tcpNoDelay()));
  subs_.push_back(nh_.subscribe(opt_.camera_info_topic, 10, &Node::on_camera_info, this));
  if (!opt_.depth_topic.empty() && opt_.run.depth)
    subs_.push_back(nh_.subscribe(opt_.depth_topic, 30, &Node::on_depth, this, ros::TransportHints().tcpNoDelay()));
  if (!opt_.imu_topic.empty()) subs_.push_back(nh_.subscribe(opt_.imu_topic, 1000, &Node::on_imu, this));
  // The stamps of /tf's moving links, to tell a gap in the odometry (odometry_pose).
  if (opt_.odometry == OdomInput::kTf) subs_.push_back(nh_.subscribe("/tf", 1000, &Node::on_tf, this));
  if (opt_.odometry == OdomInput::kTopic) subs_.push_back(nh_.subscribe(opt_.odom_topic, 200, &Node::on_odometry, this));
  if (!opt_.detections_topic.empty())
    subs_.push_back(nh_.subscribe(opt_.detections_topic, 100, &Node::on_detections, this));

  markers_pub_ = pnh_.advertise<visualization_msgs::MarkerArray>("markers", 10, true);
  path_pub_ = pnh_.advertise<nav_msgs::Path>("keyframes", 10, true);

  ros::NodeHandle spnh(pnh_);
  spnh.setCallbackQueue(&service_queue_);
  services_.push_back(spnh.advertiseService("save", &Node::on_save, this));
  services_.push_back(spnh.advertiseService("finish", &Node::on_finish, this));
  services_.push_back(spnh.advertiseService("reset", &Node::on_reset, this));
  if (frames_replayed_ > 0) {  // the resumed map, before the first new frame
    std::lock_guard<std::mutex> lk(sys_mu_);
    publish(prev_t_, false, Pose{});
  }
  service_spinner_ = std::make_unique<ros::AsyncSpinner>(1, &service_queue_);
  service_spinner_->start();

  running_ = true;
  worker_ = std::thread([this] { worker(); });
  ROS_INFO("objslam_ros: images %s, depth %s, odometry %s, detections %s; markers on %s",
           opt_.image_topic.c_str(), opt_.depth_topic.empty() || !opt_.run.depth ? "off" : opt_.depth_topic.c_str(),
           opt_.odometry == OdomInput::kTf      ? ("TF " + opt_.odom_frame + " -> camera").c_str()
           : opt_.odometry == OdomInput::kTopic ? opt_.odom_topic.c_str()
                                                : "none (the map is built with the camera held fixed)",
           opt_.detections_topic.empty() ? opt_.model.c_str() : opt_.detections_topic.c_str(),
           markers_pub_.getTopic().c_str());
  return true;
}

void Node::stop() {
  {
    std::lock_guard<std::mutex> lk(in_mu_);
    if (stop_) return;
    stop_ = true;
    counters_.frames_dropped += frames_.size();  // never processed: said, not hidden
    frames_.clear();
  }
  in_cv_.notify_all();
  if (worker_.joinable()) worker_.join();
  if (service_spinner_) service_spinner_->stop();
  for (auto& s : subs_) s.shutdown();
}

// ---------------------------------------------------------------------------
// Callbacks: a push under in_mu_, never a wait.
// ---------------------------------------------------------------------------

void Node::on_image(const sensor_msgs::ImageConstPtr& msg) {
  std::uint64_t dropped = 0;
  double stall_s = 0;
  {
    std::lock_guard<std::mutex> lk(in_mu_);
    if (stop_) return;
    ++counters_.frames_received;
    // A repeated or older stamp than the newest frame taken: dropped here,
    // before it takes a place in the queue or moves the seq count.
    const std::int64_t t = stamp_ns(msg->header.stamp);
    if (have_newest_image_ && t <= newest_image_t_) {
      const bool dup = t == newest_image_t_;
      ++(dup ? counters_.frames_duplicate : counters_.frames_out_of_order);
      ROS_WARN_THROTTLE(5.0, "objslam_ros: frame at %.6f %s the newest (%.6f): dropped", static_cast<double>(t) * 1e-9,
                        dup ? "repeats" : "is older than", static_cast<double>(newest_image_t_) * 1e-9);
      return;
    }
    have_newest_image_ = true;
    newest_image_t_ = t;
    // header.seq counts the publisher's frames: a jump is frames lost before
    // they reached this node (transport, or a publisher that skipped them).
    if (have_seq_ && msg->header.seq > last_seq_ + 1) counters_.frames_seq_gaps += msg->header.seq - last_seq_ - 1;
    have_seq_ = true;
    last_seq_ = msg->header.seq;
    // A camera that went silent and came back (by arrival time: a stall is
    // what the robot lived through, whatever the stamps say).
    const auto now = Clock::now();
    if (have_arrival_) {
      const double silent = std::chrono::duration<double>(now - last_arrival_).count();
      if (silent > opt_.stall_after_s) {
        ++counters_.camera_stalls;
        stall_s = silent;
      }
    }
    have_arrival_ = true;
    last_arrival_ = now;
    if (frames_.size() >= static_cast<std::size_t>(opt_.queue_size)) {
      frames_.pop_front();
      dropped = ++counters_.frames_dropped;
    }
    frames_.push_back(msg);
  }
  in_cv_.notify_all();
  if (stall_s > 0) ROS_WARN("objslam_ros: %s silent for %.2f s; frames again", opt_.image_topic.c_str(), stall_s);
  if (dropped) ROS_WARN_THROTTLE(5.0, "objslam_ros: %llu frames dropped so far (processing slower than input)",
                                 static_cast<unsigned long long>(dropped));
}

void Node::on_depth(const sensor_msgs::ImageConstPtr& msg) {
  {
    std::lock_guard<std::mutex> lk(in_mu_);
    depth_.push_back(msg);
    newest_.depth = std::max(newest_.depth, stamp_ns(msg->header.stamp));
    // Bounded memory, but enough to pair every frame waiting in the queue
    // (~0.5 s at 30 Hz more): a worker held up for a while must still find
    // the depth of the frames queued behind it.
    while (depth_.size() > static_cast<std::size_t>(opt_.queue_size) + 16) depth_.pop_front();
  }
  in_cv_.notify_all();
}

void Node::on_camera_info(const sensor_msgs::CameraInfoConstPtr& msg) {
  Intrinsics K;
  K.fx = msg->K[0];
  K.fy = msg->K[4];
  K.cx = msg->K[2];
  K.cy = msg->K[5];
  K.width = static_cast<int>(msg->width);
  K.height = static_cast<int>(msg->height);
  bool changed = false;
  {
    std::lock_guard<std::mutex> lk(in_mu_);
    if (!have_K_) {
      if (!(K.fx > 0 && K.fy > 0 && K.width > 0 && K.height > 0)) {
        ROS_WARN_THROTTLE(10.0, "objslam_ros: camera_info without a usable K (fx %g fy %g, %dx%d): ignored", K.fx,
                          K.fy, K.width, K.height);
        return;
      }
      K_ = K;
      have_K_ = true;
    } else if (K.fx != K_.fx || K.fy != K_.fy || K.cx != K_.cx || K.cy != K_.cy || K.width != K_.width ||
               K.height != K_.height) {
      changed = ++counters_.camera_info_changed == 1;
    }
  }
  in_cv_.notify_all();
  if (changed) ROS_WARN("objslam_ros: camera_info changed; the first one's intrinsics stay in use");
}

void Node::on_imu(const sensor_msgs::ImuConstPtr& msg) {
  hal::ImuSample s;
  s.t_ns = stamp_ns(msg->header.stamp);
  s.accel = Vec3(msg->linear_acceleration.x, msg->linear_acceleration.y, msg->linear_acceleration.z);
  {
    std::lock_guard<std::mutex> lk(in_mu_);
    imu_.push_back(s);
    newest_.imu = std::max(newest_.imu, s.t_ns);
    while (imu_.size() > 4000) imu_.pop_front();
  }
  in_cv_.notify_all();
}

void Node::on_odometry(const nav_msgs::OdometryConstPtr& msg) {
  {
    std::lock_guard<std::mutex> lk(in_mu_);
    odom_.push_back(msg);
    newest_.odom = std::max(newest_.odom, stamp_ns(msg->header.stamp));
    while (odom_.size() > 2000) odom_.pop_front();
  }
  in_cv_.notify_all();
}

void Node::on_tf(const tf2_msgs::TFMessageConstPtr& msg) {
  std::lock_guard<std::mutex> lk(in_mu_);
  for (const auto& t : msg->transforms) {
    auto& st = tf_stamps_[strip_slash(t.child_frame_id)];
    const std::int64_t ns = stamp_ns(t.header.stamp);
    if (!st.empty() && ns <= st.back()) continue;  // tf2 keeps the first of equal stamps too
    st.push_back(ns);
    while (st.size() > 4000) st.pop_front();
  }
}

void Node::on_detections(const objslam_msgs::Detection2DArrayConstPtr& msg) {
  {
    std::lock_guard<std::mutex> lk(in_mu_);
    detections_.push_back(msg);
    newest_.detections = std::max(newest_.detections, stamp_ns(msg->header.stamp));
    while (detections_.size() > static_cast<std::size_t>(opt_.queue_size) + 256) detections_.pop_front();
  }
  in_cv_.notify_all();
}

// ---------------------------------------------------------------------------
// The worker
// ---------------------------------------------------------------------------

void Node::worker() {
  while (true) {
    sensor_msgs::ImageConstPtr img;
    {
      std::unique_lock<std::mutex> lk(in_mu_);
      in_cv_.wait(lk, [this] { return stop_ || !frames_.empty(); });
      if (stop_) return;
      img = frames_.front();
      frames_.pop_front();
    }
    process(img);
  }
}

/// Whether every input of the frame at t_ns is here. A stream is waited for
/// while it has delivered, its newest message is older than the frame and
/// not older than stale_after (then the frame's match may still come; a
/// stream that stopped is not waited for, so a dead sensor does not cost
/// sync_timeout per frame). A stream that never delivered is waited for on
/// the first frame only (it may start a moment after the images). The newest
/// stamps are kept apart from the queues, which the worker empties as it
/// uses their messages.
bool Node::inputs_ready(std::int64_t t_ns, const std::string& camera_frame, bool first) const {
  if (!have_K_) return false;
  const auto stale_ns = static_cast<std::int64_t>(opt_.stale_s * 1e9);
  auto waiting = [&](bool enabled, bool any, std::int64_t newest) {
    if (!enabled) return false;
    if (!any) return first;
    return newest < t_ns && newest >= t_ns - stale_ns;
  };
  const bool use_depth = !opt_.depth_topic.empty() && opt_.run.depth;
  if (waiting(use_depth, newest_.depth >= 0, newest_.depth)) return false;
  if (waiting(!opt_.detections_topic.empty(), newest_.detections >= 0, newest_.detections)) return false;
  if (waiting(!opt_.imu_topic.empty(), newest_.imu >= 0, newest_.imu)) return false;
  if (opt_.odometry == OdomInput::kTopic) {
    if (waiting(true, newest_.odom >= 0, newest_.odom)) return false;
    // The first frame also waits for the static link from the odometry's
    // frame to the camera: tf2's listener may bring it a moment after /odom
    // (later frames do not wait for a link that never comes).
    if (first && !odom_.empty()) {
      const std::string child = strip_slash(odom_.back()->child_frame_id);
      if (!child.empty() && child != camera_frame && !tf_->canTransform(child, camera_frame, ros::Time(0))) return false;
    }
  }
  if (opt_.odometry == OdomInput::kTf) {
    if (tf_->canTransform(opt_.odom_frame, camera_frame, to_stamp(t_ns))) return true;
    // Not yet: the newest transform of the chain tells whether it may still come.
    try {
      const auto latest = tf_->lookupTransform(opt_.odom_frame, camera_frame, ros::Time(0));
      const std::int64_t newest = stamp_ns(latest.header.stamp);
      return !(newest < t_ns && newest >= t_ns - stale_ns);
    } catch (const std::exception&) {
      return !first;  // no chain at all
    }
  }
  return true;
}

/// T_odom_cam at t_ns from TF or the odometry topic; false when there is none
/// (stale, missing, or no transform from the odometry's child frame to the camera).
bool Node::odometry_pose(std::int64_t t_ns, const std::string& camera_frame, Pose* T_odom_cam) {
  if (opt_.odometry == OdomInput::kNone) return false;
  try {
    if (opt_.odometry == OdomInput::kTf) {
      const auto tr = tf_->lookupTransform(opt_.odom_frame, camera_frame, to_stamp(t_ns));
      // tf2 interpolates between any two transforms, however far apart: a
      // frame inside a gap of the odometry would get a made-up pose. Every
      // moving link of the chain must have a transform within odom_max_dt.
      std::vector<std::string> chain;
      tf_->_chainAsVector(opt_.odom_frame, to_stamp(t_ns), camera_frame, to_stamp(t_ns), opt_.odom_frame, chain);
      const auto max_dt = static_cast<std::int64_t>(opt_.odom_max_dt_s * 1e9);
      {
        std::lock_guard<std::mutex> lk(in_mu_);
        for (const std::string& f : chain) {
          // The root's own parent link (map -> odom, which this node publishes) is not odometry.
          if (f == opt_.odom_frame) continue;
          const auto it = tf_stamps_.find(f);
          if (it == tf_stamps_.end()) continue;  // the root, or a /tf_static link
          const auto& st = it->second;
          const auto after = std::lower_bound(st.begin(), st.end(), t_ns);
          const bool near_after = after != st.end() && *after - t_ns <= max_dt;
          const bool near_before = after != st.begin() && t_ns - *(after - 1) <= max_dt;
          if (!near_after && !near_before) {
            ROS_WARN_THROTTLE(5.0, "objslam_ros: odometry gap: no /tf transform of '%s' within %.3f s of the frame at %.6f",
                              f.c_str(), opt_.odom_max_dt_s, static_cast<double>(t_ns) * 1e-9);
            return false;
          }
        }
      }
      const auto& a = tr.transform;
      return pose_from_ros(a.translation.x, a.translation.y, a.translation.z, a.rotation.x, a.rotation.y,
                           a.rotation.z, a.rotation.w, T_odom_cam);
    }
    // Topic: interpolated between the messages around t_ns, else the nearest within odom_max_dt.
    nav_msgs::OdometryConstPtr before, after;
    {
      std::lock_guard<std::mutex> lk(in_mu_);
      for (const auto& m : odom_) {
        const std::int64_t t = stamp_ns(m->header.stamp);
        if (t <= t_ns) before = m;
        if (t >= t_ns) {
          after = m;
          break;
        }
      }
    }
    auto pose_of = [](const nav_msgs::Odometry& m, Pose* p) {
      const auto& q = m.pose.pose;
      return pose_from_ros(q.position.x, q.position.y, q.position.z, q.orientation.x, q.orientation.y,
                           q.orientation.z, q.orientation.w, p);
    };
    Pose T_odom_base;
    const auto max_dt = static_cast<std::int64_t>(opt_.odom_max_dt_s * 1e9);
    const nav_msgs::Odometry* ref = nullptr;
    if (before && after && before != after) {
      Pose A, B;
      if (!pose_of(*before, &A) || !pose_of(*after, &B)) return false;
      const double s = static_cast<double>(t_ns - stamp_ns(before->header.stamp)) /
                       static_cast<double>(stamp_ns(after->header.stamp) - stamp_ns(before->header.stamp));
      const Eigen::Quaterniond qa(A.R), qb(B.R);
      T_odom_base.R = qa.slerp(s, qb).normalized().toRotationMatrix();
      T_odom_base.t = (1 - s) * A.t + s * B.t;
      ref = after.get();
    } else {
      const nav_msgs::OdometryConstPtr m = before ? before : after;
      if (!m || std::llabs(stamp_ns(m->header.stamp) - t_ns) > max_dt) return false;
      if (!pose_of(*m, &T_odom_base)) return false;
      ref = m.get();
    }
    // The odometry is of its child frame (a robot's base); the camera sits on it (static TF).
    const std::string child = strip_slash(ref->child_frame_id);
    if (child.empty() || child == camera_frame) {
      *T_odom_cam = T_odom_base;
      return true;
    }
    const auto tr = tf_->lookupTransform(child, camera_frame, ros::Time(0));
    const auto& a = tr.transform;
    Pose T_base_cam;
    if (!pose_from_ros(a.translation.x, a.translation.y, a.translation.z, a.rotation.x, a.rotation.y, a.rotation.z,
                       a.rotation.w, &T_base_cam))
      return false;
    *T_odom_cam = T_odom_base * T_base_cam;
    return true;
  } catch (const std::exception& e) {
    ROS_WARN_THROTTLE(5.0, "objslam_ros: no odometry for the frame at %.6f: %s", static_cast<double>(t_ns) * 1e-9,
                      e.what());
    return false;
  }
}

bool Node::init_system(std::string* error) {
  SystemConfig cfg;
  const bool use_depth = !opt_.depth_topic.empty() && opt_.run.depth;
  if (!sim::make_system_config(opt_.run, use_depth, &cfg, error)) return false;
  cfg.odometry_expected = opt_.odometry != OdomInput::kNone;
  io::Diagnostics diag;
  const PriorsTable* priors = sim::load_priors_table(opt_.run.priors_file, diag, &priors_source_, error);
  if (!priors) return false;
  sys_ = std::make_unique<System>();
  const Status s = sys_->init(cfg, K_, priors);
  if (s != Status::kOk) {
    *error = std::string("cannot initialise the system: ") + to_string(s);
    sys_.reset();
    return false;
  }
  sys_ready_ = true;
  return true;
}

/// Waits (at most sync_timeout) for the frame's other inputs and takes them;
/// false when the frame is not to be processed (out of order, no camera_info, stopping).
bool Node::take_inputs(std::int64_t t_ns, const std::string& camera_frame, std::chrono::steady_clock::time_point t0,
                       FrameInputs* in) {
  std::unique_lock<std::mutex> lk(in_mu_);
  if (have_prev_t_ && t_ns <= prev_t_) {
    ++counters_.frames_out_of_order;
    lk.unlock();
    ROS_WARN_THROTTLE(5.0, "objslam_ros: frame at %.6f not later than the previous one: skipped",
                      static_cast<double>(t_ns) * 1e-9);
    return false;
  }
  const auto deadline = t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(opt_.sync_timeout_s));
  bool ready = inputs_ready(t_ns, camera_frame, !processed_any_);
  while (!ready && !stop_ && Clock::now() < deadline) {
    // Also woken by every callback; the 5 ms bound is for TF, which arrives on tf2's own thread.
    in_cv_.wait_until(lk, std::min(deadline, Clock::now() + std::chrono::milliseconds(5)));
    ready = inputs_ready(t_ns, camera_frame, !processed_any_);
  }
  if (stop_) {
    ++counters_.frames_dropped;  // taken from the queue but never processed: said, not hidden
    return false;
  }
  if (!ready) ++counters_.sync_timeouts;
  if (!have_K_) {
    ++counters_.frames_before_camera_info;
    return false;
  }
  in->K = K_;
  const auto max_dt = static_cast<std::int64_t>(opt_.max_dt_s * 1e9);
  const long di = nearest(depth_, t_ns, max_dt);
  if (di >= 0) in->depth = depth_[static_cast<std::size_t>(di)];
  const long ki = nearest(detections_, t_ns, max_dt);
  if (ki >= 0) {
    in->detections = detections_[static_cast<std::size_t>(ki)];
    // Each detection message is for one frame: it and older ones are used up.
    detections_.erase(detections_.begin(), detections_.begin() + ki + 1);
  }
  // The accelerometer sample is the newest at or before the frame (as ReplayImu's).
  for (const auto& s : imu_) {
    if (s.t_ns > t_ns) break;
    in->have_imu = true;
    in->imu = s;
  }
  // What no later frame can use any more.
  while (imu_.size() > 1 && imu_[1].t_ns <= t_ns) imu_.pop_front();
  while (!depth_.empty() && stamp_ns(depth_.front()->header.stamp) < t_ns - max_dt) depth_.pop_front();
  while (odom_.size() > 2 && stamp_ns(odom_[1]->header.stamp) < t_ns - static_cast<std::int64_t>(1e9)) odom_.pop_front();
  if (!opt_.depth_topic.empty() && opt_.run.depth && !in->depth) ++counters_.frames_without_depth;
  if (!opt_.detections_topic.empty() && !in->detections) ++counters_.frames_without_detections;
  have_prev_t_ = true;
  prev_t_ = t_ns;
  return true;
}

/// The frame's images into `frame` (views of `colour` and `depth`), decoded as
/// the bag reader decodes them; false when the colour image the detector
/// needs cannot be decoded (the frame is skipped; a bad depth image only warns).
bool Node::decode_images(const sensor_msgs::Image& img, const sensor_msgs::ImageConstPtr& depth_msg,
                         sim::ColourImage& colour, sim::DepthImage& depth, hal::RgbdFrame& frame) {
  std::string err;
  if (onnx_) {  // only a detector looks at the colours (as in `objslam run`)
    if (!sim::decode_colour_image(img, colour, err)) {
      {
        std::lock_guard<std::mutex> lk(in_mu_);
        ++counters_.frames_bad_image;
      }
      ROS_WARN_THROTTLE(5.0, "objslam_ros: %s: %s; frame skipped", opt_.image_topic.c_str(), err.c_str());
      return false;
    }
    frame.colour.format = colour.format;
    frame.colour.data = colour.data.data();
    frame.colour.width = colour.width;
    frame.colour.height = colour.height;
    frame.colour.stride_bytes = static_cast<std::size_t>(colour.width) * static_cast<std::size_t>(colour.channels());
  }
  if (!depth_msg) return true;
  if (!sim::decode_depth_image(*depth_msg, depth, err)) {
    ROS_WARN_THROTTLE(5.0, "objslam_ros: %s: %s; frame without depth", opt_.depth_topic.c_str(), err.c_str());
    return true;
  }
  frame.depth.kind = DepthView::Kind::kRawU16;
  frame.depth.data = depth.data.data();
  frame.depth.width = depth.width;
  frame.depth.height = depth.height;
  frame.depth.stride_bytes = static_cast<std::size_t>(depth.width) * sizeof(std::uint16_t);
  frame.depth.metres_per_unit = sim::kBagMetresPerUnit;
  return true;
}

/// The topic's detections of the frame, checked as detections.csv's rows are
/// (io::validate_detection), into topic_det_; the number refused.
std::uint64_t Node::take_topic_detections(const objslam_msgs::Detection2DArrayConstPtr& msg, std::int64_t t_ns) {
  auto& topic_dets = static_cast<FrameDetections&>(*topic_det_);
  topic_dets.dets.clear();
  if (!msg) return 0;
  std::uint64_t invalid = 0;
  const io::DetectionReadOptions ro;
  for (const auto& d : msg->detections) {
    io::DetectionRow row;
    row.t_ns = t_ns;
    row.label = d.label;
    row.score = d.score;
    row.box = Box(d.x_min, d.y_min, d.x_max, d.y_max);
    row.instance = d.instance;
    std::string why;
    if (!io::validate_detection(row, ro, why)) {
      ++invalid;
      ROS_WARN_THROTTLE(5.0, "objslam_ros: %s: detection '%s' refused: %s", opt_.detections_topic.c_str(),
                        d.label.c_str(), why.c_str());
      continue;
    }
    topic_dets.dets.push_back(io::to_core(row));
  }
  return invalid;
}

Status Node::feed(const hal::RgbdFrame& frame, bool odom_valid, const Pose& T_odom_cam, bool have_imu,
                  const hal::ImuSample& imu_sample, hal::Detector& detector, Clock::time_point t0) {
  FrameOdometry odom;
  odom.valid = odom_valid;
  odom.T_odom_cam = T_odom_cam;
  FrameImu imu;
  imu.have = have_imu;
  imu.sample = imu_sample;
  sim::FrameTiming timing;
  const Status fs = sim::process_frame(*sys_, opt_.run, frame, odom, detector, &imu, buffers_, t0, &timing);
  finished_ = false;
  if (sys_->last_was_keyframe()) keyframes_.push_back(Keyframe{sys_->anchor_keyframe(), frame.t_ns, sys_->current_pose()});
  // As objslam-live and `objslam run`: a frame without a pose of its own
  // (before the first odometry, inside a gap) is not in trajectory.txt. Bounded
  // as objslam-live's (--max-trajectory): when full, every second pose goes.
  io::thin_if_full(&trajectory_, kMaxTrajectory);
  if (sys_->pose_valid()) trajectory_.push_back(io::TrajectoryRow{frame.t_ns, sys_->current_pose()});
  // The journal: what the core was given (the detections as the detector left
  // them in buffers_, the depth as decoded), so that a resume rebuilds it;
  // nothing without checkpoints (it would only grow).
  if (opt_.checkpoint_every <= 0) return fs;
  checkpoint::JournalFrame j;
  j.t_ns = frame.t_ns;
  j.odom_valid = odom_valid;
  j.odom = T_odom_cam;
  j.accel_valid = have_imu;
  j.accel = imu_sample.accel;
  j.detections.assign(buffers_.dets.begin(), buffers_.dets.end());
  const bool use_depth = !opt_.depth_topic.empty() && opt_.run.depth;
  journal_.add(j, use_depth && frame.depth.valid() ? &frame.depth : nullptr);
  return fs;
}

void Node::process(const sensor_msgs::ImageConstPtr& img) {
  const auto t0 = Clock::now();
  const std::int64_t t_ns = stamp_ns(img->header.stamp);
  const std::string camera_frame = opt_.camera_frame.empty() ? strip_slash(img->header.frame_id) : opt_.camera_frame;

  // 1. The frame's other inputs (a bounded wait), its odometry and images, as the HAL's RgbdFrame.
  FrameInputs in;
  if (!take_inputs(t_ns, camera_frame, t0, &in)) return;
  Pose T_odom_cam;
  const bool odom_valid = odometry_pose(t_ns, camera_frame, &T_odom_cam);
  hal::RgbdFrame frame;
  frame.t_ns = t_ns;
  frame.sequence = img->header.seq;
  frame.intrinsics = in.K;
  sim::ColourImage colour;
  sim::DepthImage depth;
  if (!decode_images(*img, in.depth, colour, depth, frame)) return;
  const std::uint64_t invalid = take_topic_detections(in.detections, t_ns);

  // 2. The frame through the System on objslam run's per-frame path, then what is published.
  {
    std::lock_guard<std::mutex> lk(sys_mu_);
    std::string err;
    if (!sys_ready_ && !init_system(&err)) {
      ROS_ERROR("objslam_ros: %s", err.c_str());
      ros::requestShutdown();
      return;
    }
    const Status fs = feed(frame, odom_valid, T_odom_cam, in.have_imu, in.imu, *detector_, t0);
    if (fs != Status::kOk && fs != Status::kNotFound)
      ROS_WARN_THROTTLE(5.0, "objslam_ros: frame at %.6f: %s", static_cast<double>(t_ns) * 1e-9, to_string(fs));
    publish(t_ns, odom_valid, T_odom_cam);
    {
      // Counted before a checkpoint of this frame, so that its counts include it.
      std::lock_guard<std::mutex> ilk(in_mu_);
      processed_any_ = true;
      ++counters_.frames_processed;
      if (!odom_valid) ++counters_.frames_without_odometry;
      counters_.detections_invalid += invalid;
    }
    const bool due = opt_.checkpoint_every > 0 &&
                     ((sys_->last_was_keyframe() &&
                       sys_->counters().keyframes % static_cast<std::uint64_t>(opt_.checkpoint_every) == 0) ||
                      journal_.pending_frames() >= kMaxPendingFrames);
    if (due && !checkpoint(&err)) ROS_ERROR_THROTTLE(5.0, "objslam_ros: checkpoint: %s", err.c_str());
  }
  // ~fault's slow detector: the time a slow forward pass would take, really
  // spent, so that frames pile up behind it as they would.
  if (faulty_det_ && faulty_det_->last_latency_ns() > 0)
    std::this_thread::sleep_for(std::chrono::nanoseconds(faulty_det_->last_latency_ns()));
  const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  std::lock_guard<std::mutex> lk(in_mu_);
  counters_.frame_ms_sum += ms;
  counters_.frame_ms_max = std::max(counters_.frame_ms_max, ms);
}

/// Markers, keyframe path and TF map->odom of the System's current state (sys_mu_ held).
void Node::publish(std::int64_t t_ns, bool have_odom, const Pose& T_odom_cam) {
  const ros::Time stamp = to_stamp(t_ns);
  markers_pub_.publish(markers_.update(io::map_rows(*sys_), opt_.map_frame, stamp));
  {
    std::lock_guard<std::mutex> lk(in_mu_);
    counters_.landmarks_deleted = deleted_before_ + markers_.deleted();
  }

  // The keyframes still in the window follow the solver; older ones keep their last estimate.
  for (auto it = keyframes_.rbegin(); it != keyframes_.rend(); ++it) {
    Pose T;
    if (!sys_->solver().pose(it->id, &T)) break;
    it->T_w_c = T;
  }
  nav_msgs::Path path;
  path.header.frame_id = opt_.map_frame;
  path.header.stamp = stamp;
  path.poses.reserve(keyframes_.size());
  for (const Keyframe& k : keyframes_) {
    geometry_msgs::PoseStamped p;
    p.header.frame_id = opt_.map_frame;
    p.header.stamp = to_stamp(k.t_ns);
    p.pose = to_ros_pose(k.T_w_c);
    path.poses.push_back(p);
  }
  path_pub_.publish(path);

  // map -> odom: what the objects correct of the odometry, T_map_cam * T_odom_cam^-1.
  if (have_odom && sys_->pose_valid() && opt_.odometry != OdomInput::kNone) {
    const Pose T_map_odom = sys_->current_pose() * T_odom_cam.inverse();
    geometry_msgs::TransformStamped tr;
    tr.header.stamp = stamp;
    tr.header.frame_id = opt_.map_frame;
    tr.child_frame_id = opt_.odometry == OdomInput::kTf ? opt_.odom_frame
                        : odom_.empty()                 ? std::string("odom")
                                                        : strip_slash(odom_.back()->header.frame_id);
    const geometry_msgs::Pose p = to_ros_pose(T_map_odom);
    tr.transform.translation.x = p.position.x;
    tr.transform.translation.y = p.position.y;
    tr.transform.translation.z = p.position.z;
    tr.transform.rotation = p.orientation;
    tf_broadcaster_.sendTransform(tr);
  }
}

// ---------------------------------------------------------------------------
// Services and outputs
// ---------------------------------------------------------------------------

NodeCounters Node::counters() const {
  std::lock_guard<std::mutex> lk(in_mu_);
  return counters_;
}

std::string Node::summary_line() const {
  const NodeCounters c = counters();
  char b[1024];
  std::snprintf(b, sizeof b,
                "objslam_ros: frames received %llu, processed %llu, dropped %llu (processing slower than input), "
                "lost before the node %llu, camera stalls %llu, duplicates %llu, out of order %llu, before camera_info %llu, without depth %llu, "
                "without detections %llu, without odometry %llu, sync timeouts %llu, invalid detections %llu, "
                "landmarks deleted %llu, resets %llu, signals %llu, checkpoints %llu, resumes %llu; per frame mean %.2f ms, "
                "max %.2f ms",
                static_cast<unsigned long long>(c.frames_received), static_cast<unsigned long long>(c.frames_processed),
                static_cast<unsigned long long>(c.frames_dropped), static_cast<unsigned long long>(c.frames_seq_gaps),
                static_cast<unsigned long long>(c.camera_stalls), static_cast<unsigned long long>(c.frames_duplicate),
                static_cast<unsigned long long>(c.frames_out_of_order),
                static_cast<unsigned long long>(c.frames_before_camera_info),
                static_cast<unsigned long long>(c.frames_without_depth),
                static_cast<unsigned long long>(c.frames_without_detections),
                static_cast<unsigned long long>(c.frames_without_odometry),
                static_cast<unsigned long long>(c.sync_timeouts), static_cast<unsigned long long>(c.detections_invalid),
                static_cast<unsigned long long>(c.landmarks_deleted), static_cast<unsigned long long>(c.resets),
                static_cast<unsigned long long>(c.signals), static_cast<unsigned long long>(c.checkpoints),
                static_cast<unsigned long long>(c.resumes), c.frames_processed ? c.frame_ms_sum / static_cast<double>(c.frames_processed) : 0.0, c.frame_ms_max);
  return b;
}

/// map.csv, map.ply (io's writers, as `objslam run`) and summary.json (sys_mu_ held).
bool Node::write_outputs(std::string* message) {
  if (!sys_ready_) {
    *message = "nothing to save: no frame processed yet";
    return false;
  }
  const std::vector<io::MapRow> rows = io::map_rows(*sys_);
  const NodeCounters c = counters();
  const SystemCounters& sc = sys_->counters();
  io::JsonObject counters;
  for (const CounterField& f : kCounters) counters.add(f.name, static_cast<std::int64_t>(c.*f.field));
  counters.add("frames_replayed", static_cast<std::int64_t>(frames_replayed_))
      .add("core_keyframes", static_cast<std::int64_t>(sc.keyframes))
      .add("core_odometry_gaps", static_cast<std::int64_t>(sc.odometry_gaps))
      .add("core_frames_held", static_cast<std::int64_t>(sc.frames_held))
      .add("core_gaps_bridged", static_cast<std::int64_t>(sc.gaps_bridged))
      .add("core_landmarks_merged", static_cast<std::int64_t>(sc.landmarks_merged))
      .add("core_landmarks_pruned", static_cast<std::int64_t>(sc.landmarks_pruned));
  io::JsonObject summary;
  summary.add("program", "objslam_ros")
      .add("landmarks", static_cast<std::int64_t>(rows.size()))
      .add("priors_table", priors_source_)
      .add("frame_ms_mean", c.frames_processed ? c.frame_ms_sum / static_cast<double>(c.frames_processed) : 0.0)
      .add("frame_ms_max", c.frame_ms_max);
  summary.add("counters", counters);
  io::Diagnostics diag;
  const std::string& d = opt_.out_dir;
  if (!io::write_map_csv(d + "/map.csv", rows, diag) || !io::write_map_ply(d + "/map.ply", rows, diag) ||
      !io::write_trajectory(d + "/trajectory.txt", trajectory_, diag) ||
      !io::write_summary_json(d + "/summary.json", summary, diag)) {
    *message = "cannot save:";
    for (const auto& item : diag.items()) *message += " " + item.str();
    return false;
  }
  *message = "wrote " + d + "/map.csv, map.ply, trajectory.txt, summary.json (" + std::to_string(rows.size()) + " landmarks); " +
             summary_line();
  return true;
}

/// A checkpoint (sys_mu_ held): the journal's new segment, the outputs, then
/// the manifest, the commit point (objslam/apps/checkpoint.hpp).
bool Node::checkpoint(std::string* message) {
  if (!sys_ready_) return true;  // nothing processed since the start or a reset
  io::Diagnostics diag;
  if (!journal_.write_segment(diag)) {
    *message = diag.items().empty() ? "cannot write the journal" : diag.items().front().str();
    return false;
  }
  checkpoint::Manifest m;
  m.program = kProgram;
  m.camera = opt_.image_topic;
  m.fingerprint = checkpoint::fingerprint(*sys_);
  {
    std::lock_guard<std::mutex> lk(in_mu_);
    ++counters_.checkpoints;
    m.last_t_ns = prev_t_;
    m.K = K_;
    m.counts = checkpoint::to_counts(counters_, kCounters);
  }
  m.depth = !opt_.depth_topic.empty() && opt_.run.depth;
  if (!write_outputs(message)) return false;
  if (!journal_.commit(m, diag)) {
    *message = diag.items().empty() ? "cannot write the manifest" : diag.items().front().str();
    return false;
  }
  return true;
}

bool Node::checkpoint_now(std::string* message) {
  std::lock_guard<std::mutex> lk(sys_mu_);
  if (opt_.checkpoint_every <= 0) return *message = "no checkpoint (~checkpoint_every 0)", true;
  if (!sys_ready_) return *message = "no checkpoint: no frame processed", true;
  const bool ok = checkpoint(message);
  if (ok) *message = "checkpoint in " + journal_.dir() + " (" + std::to_string(journal_.frames()) + " frames)";
  return ok;
}

void Node::note_signal() {
  std::lock_guard<std::mutex> lk(in_mu_);
  ++counters_.signals;
}

/// ~resume: the System rebuilt from the checkpoint's journal (its frames
/// through the same per-frame path, with the journalled depth), checked
/// against the checkpoint's fingerprint; the counters go on from the
/// checkpoint's. False with *error (the node does not start).
bool Node::resume(std::string* error) {
  io::Diagnostics diag;
  checkpoint::Manifest m;
  m.program = kProgram;
  std::vector<checkpoint::JournalFrame> frames;
  std::vector<checkpoint::DepthFrame> depth;
  auto fail = [&](const std::string& why) {
    *error = "~resume " + opt_.resume + ": " + why;
    return false;
  };
  if (!journal_.load(&m, &frames, diag, &depth)) {
    std::string all;
    for (const auto& item : diag.items()) all += (all.empty() ? "" : "; ") + item.str();
    return fail(all);
  }
  NodeCounters restored;
  std::string bad;
  if (!checkpoint::from_counts(m.counts, kCounters, &restored, &bad))
    return fail("unknown counter '" + bad + "' in " + journal_.manifest_path());
  std::lock_guard<std::mutex> lk(sys_mu_);
  K_ = m.K;
  have_K_ = true;
  if (!init_system(error)) return false;
  auto& dets = static_cast<FrameDetections&>(*topic_det_);
  std::size_t di = 0;
  for (const checkpoint::JournalFrame& j : frames) {
    hal::RgbdFrame frame;
    frame.t_ns = j.t_ns;
    frame.intrinsics = K_;
    while (di < depth.size() && depth[di].t_ns < j.t_ns) ++di;
    if (di < depth.size() && depth[di].t_ns == j.t_ns) frame.depth = depth[di].view();
    dets.dets = j.detections;
    hal::ImuSample imu;
    imu.t_ns = j.t_ns;
    imu.accel = j.accel;
    feed(frame, j.odom_valid, j.odom, j.accel_valid, imu, dets, Clock::now());
    if (j.finish_after) {
      sys_->finish();
      finished_ = true;
    }
  }
  journal_.discard_pending();  // those frames are in the journal already
  if (checkpoint::fingerprint(*sys_) != m.fingerprint)
    return fail("replaying the journal did not rebuild the checkpointed map (a different build or parameters)");
  frames_replayed_ = frames.size();
  {
    std::lock_guard<std::mutex> ilk(in_mu_);
    counters_ = restored;
    ++counters_.resumes;
    deleted_before_ = restored.landmarks_deleted;  // the interrupted node's DELETEs
    processed_any_ = !frames.empty();
    have_prev_t_ = !frames.empty();
    prev_t_ = m.last_t_ns;
    have_newest_image_ = have_prev_t_;
    newest_image_t_ = m.last_t_ns;
  }
  ROS_INFO("objslam_ros: resumed from %s: %zu frames replayed, %zu landmarks", journal_.manifest_path().c_str(),
           frames.size(), io::map_rows(*sys_).size());
  return true;
}

bool Node::on_save(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  std::lock_guard<std::mutex> lk(sys_mu_);
  res.success = write_outputs(&res.message);
  return true;
}

bool Node::finish_and_save(std::string* message) {
  std::lock_guard<std::mutex> lk(sys_mu_);
  // Once per end of input: a second ~finish (or the one at exit after it)
  // writes the same map again instead of solving once more.
  if (sys_ready_ && !finished_) {
    sys_->finish();
    finished_ = true;
    journal_.add_finish();  // a resume replays it at the same place
    std::int64_t last_t = 0;
    {
      std::lock_guard<std::mutex> ilk(in_mu_);
      last_t = prev_t_;
    }
    publish(last_t, false, Pose{});
  }
  return write_outputs(message);
}

bool Node::on_finish(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  res.success = finish_and_save(&res.message);
  return true;
}

bool Node::on_reset(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  std::lock_guard<std::mutex> lk(sys_mu_);
  sys_.reset();
  sys_ready_ = false;  // a fresh System at the next frame
  finished_ = false;
  keyframes_.clear();
  trajectory_.clear();
  // The next checkpoint is of the new map: its journal starts again.
  journal_.restart();
  markers_pub_.publish(markers_.clear(opt_.map_frame, ros::Time::now()));
  nav_msgs::Path empty;
  empty.header.frame_id = opt_.map_frame;
  path_pub_.publish(empty);
  // The TF buffer stays: clearing it would lose the latched /tf_static
  // transforms (a robot's URDF), which are not sent again. A bag played anew
  // after a reset brings the same transforms at the same stamps.
  {
    std::lock_guard<std::mutex> ilk(in_mu_);
    // What was received for the old map is not the new map's input: an old
    // accelerometer sample would stand before the new ones, an old detection
    // message would match a new frame of the same stamp.
    depth_.clear();
    detections_.clear();
    imu_.clear();
    odom_.clear();
    ++counters_.resets;
    // The next frame starts a new map: earlier stamps may come again (a bag played anew).
    have_prev_t_ = false;
    have_newest_image_ = false;
    have_arrival_ = false;
    processed_any_ = false;
    newest_ = Newest{};
    tf_stamps_.clear();
  }
  res.success = true;
  res.message = "map reset";
  return true;
}

}  // namespace objslam::ros_node
