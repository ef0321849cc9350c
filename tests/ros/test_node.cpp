// objslam_ros against `objslam run` on the same bag, through a real ROS
// master: a synthetic scene as a TUM-like bag with its detections on the
// node's topic, played by rosbag's player at its recorded rate (30 Hz), the
// node subscribed to it (TF odometry world -> camera, the detections topic),
// and this suite subscribed to the node's markers. After the playback the
// suite calls ~finish (the final solve `objslam run` does at the end of a
// sequence) and checks the markers against `objslam run --bag`'s map.csv:
// the same landmarks (count, ids, labels), centroids and semi-axes within
// 1e-6 m, rotations within 3e-6 rad. No frame may be dropped or lost, and the
// node's own map.csv (io's writer, as objslam run's) must be objslam run's
// byte for byte: the node's System saw the same inputs. Then ~reset clears
// the markers, and the bag played again gives the same map once more; and a
// node taking the odometry from nav_msgs/Odometry instead of TF gives it too;
// and the node's default detector (the ONNX model) gives objslam run --model's map.
//
// On a loaded machine: the map is compared byte for byte, so no frame may
// miss an input. The nodes wait up to 5 s (~sync_timeout, 0.25 s by default)
// for a frame's depth, detections and /tf: a player held up for more than
// 0.25 s between an image and its detections would otherwise give a frame
// without detections (the likely cause of the one failure of this suite seen
// under heavy load; its log was not kept). And the suite waits for the
// markers it expects (with a time-out), not for a quiet spell of marker
// messages, which a late message would end too early.
//
// Why a tolerance for the markers at all: they carry the map's doubles, and
// map.csv prints 6 decimals (half a unit of the last one is 5e-7 m, and on the
// quaternion's four components at most 2e-6 rad).
#include <catch2/catch.hpp>

#include <condition_variable>
#include <map>
#include <mutex>

#include <nav_msgs/Path.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <visualization_msgs/MarkerArray.h>

#include "io_test_util.hpp"
#include "test_support.hpp"
#include "objslam/io/map_csv.hpp"
#include "ros_test_util.hpp"

using objslam::test_io::TempDir;
using objslam::test_ros::Child;
using objslam::test_ros::count_after;
using objslam::test_ros::Master;
using objslam::test_ros::call_trigger;
using objslam::test_ros::run;

namespace {

/// The markers as RViz would hold them: ADD replaces, DELETE and DELETEALL remove.
struct MarkerState {
  std::mutex mu;
  std::condition_variable cv;
  std::map<std::pair<std::string, int>, visualization_msgs::Marker> shown;
  std::size_t messages = 0, deletes = 0, path_poses = 0;
  void apply(const visualization_msgs::MarkerArray& a) {
    {
      std::lock_guard<std::mutex> lk(mu);
      ++messages;
      for (const auto& m : a.markers) {
        if (m.action == visualization_msgs::Marker::DELETEALL) {
          shown.clear();
        } else if (m.action == visualization_msgs::Marker::DELETE) {
          deletes += shown.erase({m.ns, m.id});
        } else {
          shown[{m.ns, m.id}] = m;
        }
      }
    }
    cv.notify_all();
  }
  void path(std::size_t poses) {
    {
      std::lock_guard<std::mutex> lk(mu);
      path_poses = poses;
    }
    cv.notify_all();
  }
  /// Waits (at most timeout_s) until pred() holds with mu held; whether it did.
  template <class Pred>
  bool wait_until(Pred pred, double timeout_s) {
    std::unique_lock<std::mutex> lk(mu);
    return cv.wait_for(lk, std::chrono::duration<double>(timeout_s), pred);
  }
};

}  // namespace

TEST_CASE("objslam_ros publishes the map of objslam run on the same bag played at 30 Hz") {
  TempDir dir;
  const std::string ds = dir.file("ds"), bag = dir.file("ds.bag"), det_bag = dir.file("det.bag");
  const std::string exe = std::string("'") + OBJSLAM_EXE + "'";
  REQUIRE(run(exe + " synth --scene tiny --seed 5 --frames 60 --quiet --out '" + ds + "' --bag '" + bag + "'",
              dir.file("synth.log")) == 0);
  // The motion capture also as nav_msgs/Odometry on /odom, for the node's ~odometry topic.
  REQUIRE(run(std::string("'") + OBJSLAM_ROS_BAGDET_EXE + "' '" + bag + "' '" + ds + "/detections.csv' '" + det_bag +
                  "' --odometry /odom:world:openni_camera",
              dir.file("bagdet.log")) == 0);
  // The reference: objslam run on the very bag the node is played (it ignores the detections topic).
  REQUIRE(run(exe + " run --bag '" + det_bag + "' --detections '" + ds + "/detections.csv' --odometry gt --quiet --out '" +
                  dir.file("ref") + "'",
              dir.file("ref.log")) == 0);
  objslam::io::Diagnostics diag;
  std::vector<objslam::io::EstObject> ref;
  REQUIRE(objslam::io::read_map_csv(dir.file("ref/map.csv"), ref, diag));
  REQUIRE(ref.size() >= 2);
  const std::string ref_summary = dir.read("ref/summary.json");
  const long frames = count_after(ref_summary, "\"frames\": ");
  const long keyframes = count_after(ref_summary, "\"keyframes\": ");
  REQUIRE(frames == 60);

  Master master(dir.path);
  INFO(dir.read("rosmaster.log"));
  REQUIRE(master.up());
  ros::NodeHandle nh;
  MarkerState markers;
  auto sub = nh.subscribe<visualization_msgs::MarkerArray>(
      "/objslam_ros/markers", 100, [&](const visualization_msgs::MarkerArray::ConstPtr& a) { markers.apply(*a); });
  auto path_sub = nh.subscribe<nav_msgs::Path>("/objslam_ros/keyframes", 10,
                                               [&](const nav_msgs::Path::ConstPtr& p) { markers.path(p->poses.size()); });
  tf2_ros::Buffer tf;
  tf2_ros::TransformListener tf_listener(tf, nh);
  ros::AsyncSpinner spinner(1);
  spinner.start();

  Child node({OBJSLAM_ROS_EXE, "__name:=objslam_ros", "_detections_topic:=/objslam/detections", "_odom_frame:=world",
              "_queue_size:=64", "_sync_timeout:=5", "_out_dir:=" + dir.file("node")},
             dir.file("node.log"));
  INFO(dir.read("node.log"));
  REQUIRE(ros::service::waitForService("/objslam_ros/finish", ros::Duration(30)));

  // One playback at the recorded rate (play_to: the player starts when it is
  // connected to the node on every topic of the bag the node listens to; this
  // suite's own listeners below would satisfy --wait-for-subscribers before the
  // node is connected, and the node would miss the first messages on a loaded
  // machine), until the node says it has processed `total` frames.
  std::string msg;
  auto play_bag = [&](long total, const std::string& log) {
    const auto t_play = std::chrono::steady_clock::now();
    std::string why;
    const auto play = objslam::test_ros::play_to("/objslam_ros", det_bag, dir.file(log), &why);
    INFO(why);
    REQUIRE(play);
    REQUIRE(play->wait_exit(120) == 0);
    const double play_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_play).count();
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (std::chrono::steady_clock::now() < end) {
      REQUIRE(call_trigger("/objslam_ros/save", &msg));
      if (count_after(msg, "processed ") >= total) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    INFO(msg);
    CHECK(count_after(msg, "frames received ") == total);
    CHECK(count_after(msg, "processed ") == total);
    CHECK(count_after(msg, "dropped ") == 0);
    CHECK(count_after(msg, "lost before the node ") == 0);
    CHECK(count_after(msg, "without depth ") == 0);
    CHECK(count_after(msg, "without detections ") == 0);
    CHECK(count_after(msg, "without odometry ") == 0);
    WARN("playback " << play_s << " s for " << frames << " frames; node: " << msg);
  };
  // Whether the markers as RViz holds them are ref's landmarks (mu held): what
  // check_markers checks, without its messages, to wait for. The ~finish reply
  // comes before its markers may have reached this suite (another connection),
  // so the suite waits for the map it expects, with a time-out, rather than for
  // a quiet spell of marker messages: on a loaded machine a late message would
  // end a quiet spell too early.
  auto markers_are_ref = [&] {
    std::size_t matched = 0;
    for (const auto& o : ref) {
      const auto e = markers.shown.find({"objslam/ellipsoids", static_cast<int>(o.id)});
      if (e == markers.shown.end()) return false;
      const auto& p = e->second.pose.position;
      const auto& q = e->second.pose.orientation;
      const Eigen::Quaterniond qm(q.w, q.x, q.y, q.z), qr(o.R);
      if (std::abs(p.x - o.c.x()) >= 1e-6 || std::abs(p.y - o.c.y()) >= 1e-6 || std::abs(p.z - o.c.z()) >= 1e-6 ||
          std::abs(e->second.scale.x / 2 - o.a.x()) >= 1e-6 || std::abs(e->second.scale.y / 2 - o.a.y()) >= 1e-6 ||
          std::abs(e->second.scale.z / 2 - o.a.z()) >= 1e-6 || qm.angularDistance(qr) >= 3e-6)
        return false;
      ++matched;
    }
    return markers.shown.size() == 2 * matched;
  };
  auto settle_markers = [&] { markers.wait_until(markers_are_ref, 20); };
  // The markers as RViz holds them against objslam run's map.csv.
  auto check_markers = [&] {
    std::lock_guard<std::mutex> lk(markers.mu);
    std::size_t ellipsoids = 0;
    for (const auto& kv : markers.shown) ellipsoids += kv.first.first == "objslam/ellipsoids";
    CHECK(ellipsoids == ref.size());
    CHECK(markers.shown.size() == 2 * ref.size());
    for (const auto& o : ref) {
      INFO("landmark " << o.id << " " << o.label);
      const auto e = markers.shown.find({"objslam/ellipsoids", static_cast<int>(o.id)});
      const auto t = markers.shown.find({"objslam/labels", static_cast<int>(o.id)});
      REQUIRE(e != markers.shown.end());
      REQUIRE(t != markers.shown.end());
      CHECK(t->second.text == o.label + " " + std::to_string(o.id));
      CHECK(e->second.type == visualization_msgs::Marker::SPHERE);
      CHECK(e->second.header.frame_id == "map");
      const auto& p = e->second.pose.position;
      CHECK(std::abs(p.x - o.c.x()) < 1e-6);
      CHECK(std::abs(p.y - o.c.y()) < 1e-6);
      CHECK(std::abs(p.z - o.c.z()) < 1e-6);
      CHECK(std::abs(e->second.scale.x / 2 - o.a.x()) < 1e-6);
      CHECK(std::abs(e->second.scale.y / 2 - o.a.y()) < 1e-6);
      CHECK(std::abs(e->second.scale.z / 2 - o.a.z()) < 1e-6);
      const auto& q = e->second.pose.orientation;
      const Eigen::Quaterniond qm(q.w, q.x, q.y, q.z), qr(o.R);
      CHECK(qm.angularDistance(qr) < 3e-6);
    }
  };

  play_bag(frames, "play.log");
  REQUIRE(call_trigger("/objslam_ros/finish", &msg));
  // The node's map.csv after the final solve, written by io's writer as objslam run writes it.
  CHECK(dir.read("node/map.csv") == dir.read("ref/map.csv"));
  settle_markers();
  check_markers();
  // One pose per keyframe in the path; the correction map -> odom (here: -> world) on TF.
  CHECK(markers.wait_until([&] { return static_cast<long>(markers.path_poses) == keyframes; }, 20));
  CHECK(tf.canTransform("map", "world", ros::Time(0), ros::Duration(10)));  // waits: the listener may lag

  // ~reset: every marker goes; the same bag played again builds the same map
  // from scratch (a fresh System on the same inputs: the same numbers).
  REQUIRE(call_trigger("/objslam_ros/reset", &msg));
  CHECK(markers.wait_until([&] { return markers.shown.empty(); }, 20));
  play_bag(2 * frames, "play2.log");
  REQUIRE(call_trigger("/objslam_ros/finish", &msg));
  CHECK(count_after(msg, "resets ") == 1);
  CHECK(dir.read("node/map.csv") == dir.read("ref/map.csv"));
  settle_markers();
  check_markers();

  CHECK(node.stop(SIGINT, 20) == 0);
  CHECK(dir.read("node.log").find("dropped 0 (processing slower than input)") != std::string::npos);

  // The odometry as nav_msgs/Odometry of openni_camera (the camera frame one
  // static /tf link below it): the same poses, so the same map again.
  // A node's private parameters stay on the master after it: each next node starts from none.
  ros::param::del("/objslam_ros");
  Child odom_node({OBJSLAM_ROS_EXE, "__name:=objslam_ros", "_detections_topic:=/objslam/detections",
                   "_odometry:=topic", "_odom_topic:=/odom", "_queue_size:=64", "_sync_timeout:=5",
                   "_out_dir:=" + dir.file("node_odom")},
                  dir.file("node_odom.log"));
  INFO(dir.read("node_odom.log"));
  REQUIRE(ros::service::waitForService("/objslam_ros/finish", ros::Duration(30)));
  play_bag(frames, "play3.log");
  REQUIRE(call_trigger("/objslam_ros/finish", &msg));
  CHECK(dir.read("node_odom/map.csv") == dir.read("ref/map.csv"));
  settle_markers();
  check_markers();
  CHECK(odom_node.stop(SIGINT, 20) == 0);

  // The default detector: the ONNX model on the bag's colour images, against
  // objslam run --bag --model with the same model (the fixture network at
  // 64x64 finds boxes in the synthetic images: a map of its own).
  const std::string model = objslam::test::source_dir() + "/fixtures/models/tiny_yolov8";
  REQUIRE(run(exe + " run --bag '" + det_bag + "' --model '" + model + ".onnx' --classes '" + model +
                  ".names' --net-size 64,64 --odometry gt --quiet --out '" + dir.file("ref_onnx") + "'",
              dir.file("ref_onnx.log")) == 0);
  ref.clear();
  REQUIRE(objslam::io::read_map_csv(dir.file("ref_onnx/map.csv"), ref, diag));
  REQUIRE(ref.size() >= 1);
  ros::param::del("/objslam_ros");
  Child onnx_node({OBJSLAM_ROS_EXE, "__name:=objslam_ros", "_model:=" + model + ".onnx",
                   "_classes:=" + model + ".names", "_net_width:=64", "_net_height:=64", "_odom_frame:=world",
                   "_queue_size:=64", "_sync_timeout:=5", "_out_dir:=" + dir.file("node_onnx")},
                  dir.file("node_onnx.log"));
  INFO(dir.read("node_onnx.log"));
  REQUIRE(ros::service::waitForService("/objslam_ros/finish", ros::Duration(30)));
  {
    std::lock_guard<std::mutex> lk(markers.mu);
    markers.shown.clear();  // the previous node's latched markers
  }
  play_bag(frames, "play4.log");
  REQUIRE(call_trigger("/objslam_ros/finish", &msg));
  CHECK(dir.read("node_onnx/map.csv") == dir.read("ref_onnx/map.csv"));
  settle_markers();
  check_markers();
  CHECK(onnx_node.stop(SIGINT, 20) == 0);
}
