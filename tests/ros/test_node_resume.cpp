// objslam_ros through the two faults of issue 16 item 4 that objslam-live's
// suite (tests/apps/test_live_faults.cpp) covers for the program and this one
// covers for the node, on a 2 s synthetic bag with its detections topic:
//   1. frames out of order or duplicated: a copy of the bag in which one image
//      comes twice (the same stamp) and two older images come again later; the
//      node drops the three as they arrive, counts them, and its map is
//      `objslam run --bag`'s on the clean bag byte for byte (none reached the core);
//   2. SIGTERM at a random frame: the node (a checkpoint every 2 keyframes)
//      ends with a map.csv and trajectory.txt that `objslam eval` reads and a
//      checkpoint of every frame it processed; a node with ~resume on that
//      folder, played the whole bag again, rebuilds the map from the journal,
//      drops the frames it already has (older than its last one), processes
//      the rest and ends with the map and trajectory of the uninterrupted run.
//
// Deterministic delivery: the map is compared byte for byte, so every frame
// must reach the core with all its inputs. rosbag's player publishes at 30 Hz
// whatever the node does; what could make a frame differ on a loaded machine
// is the node's own bounded waits, so the nodes here have a queue deeper than
// the bag (no frame dropped for slowness) and a sync timeout of 5 s (a frame
// waits for its depth, detections and /tf however late the player is). Any
// loss before the node would show as a header.seq gap, which is asserted 0.
#include <catch2/catch.hpp>

#include <condition_variable>
#include <memory>
#include <mutex>
#include <random>

#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/Image.h>
#include <visualization_msgs/MarkerArray.h>

#include "io_test_util.hpp"
#include "objslam/io/map_csv.hpp"
#include "ros_test_util.hpp"

using objslam::test_io::TempDir;
using objslam::test_ros::call_trigger;
using objslam::test_ros::Child;
using objslam::test_ros::count_after;
using objslam::test_ros::Master;
using objslam::test_ros::run;

namespace {

const char* kImages = "/camera/rgb/image_color";

/// `in` copied to `out` with image `dup` published twice and images `old_a`
/// and `old_b` published again after image `after` (their headers, seq
/// included, unchanged: what a driver that resends a buffer would do).
void write_messy_bag(const std::string& in, const std::string& out, int dup, int old_a, int old_b, int after) {
  rosbag::Bag src(in, rosbag::bagmode::Read);
  rosbag::Bag dst(out, rosbag::bagmode::Write);
  std::vector<sensor_msgs::Image::ConstPtr> images;
  rosbag::View all(src);
  for (const rosbag::MessageInstance& m : all) {
    dst.write(m.getTopic(), m.getTime(), m, m.getConnectionHeader());
    if (m.getTopic() != kImages) continue;
    const auto img = m.instantiate<sensor_msgs::Image>();
    REQUIRE(img);
    images.push_back(img);
    const int i = static_cast<int>(images.size()) - 1;
    const ros::Time later = m.getTime() + ros::Duration(0.001);
    if (i == dup) dst.write(kImages, later, *img, m.getConnectionHeader());
    if (i == after) {
      REQUIRE(old_a < after);
      REQUIRE(old_b < after);
      dst.write(kImages, later, *images[static_cast<std::size_t>(old_a)], m.getConnectionHeader());
      dst.write(kImages, later + ros::Duration(0.001), *images[static_cast<std::size_t>(old_b)], m.getConnectionHeader());
    }
  }
  dst.close();
}

/// Marker messages of one node: one per processed frame.
struct MarkerCount {
  std::mutex mu;
  std::condition_variable cv;
  long messages = 0;
  void add() {
    {
      std::lock_guard<std::mutex> lk(mu);
      ++messages;
    }
    cv.notify_all();
  }
  /// Whether `n` messages came within timeout_s.
  bool wait_for(long n, double timeout_s) {
    std::unique_lock<std::mutex> lk(mu);
    return cv.wait_for(lk, std::chrono::duration<double>(timeout_s), [&] { return messages >= n; });
  }
};

}  // namespace

TEST_CASE("objslam_ros drops repeated and older frames; SIGTERM at a random frame, then ~resume ends with the same map") {
  TempDir dir;
  const std::string ds = dir.file("ds"), bag = dir.file("ds.bag"), det_bag = dir.file("det.bag");
  const std::string messy_bag = dir.file("messy.bag");
  const std::string exe = std::string("'") + OBJSLAM_EXE + "'";
  REQUIRE(run(exe + " synth --scene tiny --seed 7 --frames 60 --quiet --out '" + ds + "' --bag '" + bag + "'",
              dir.file("synth.log")) == 0);
  REQUIRE(run(std::string("'") + OBJSLAM_ROS_BAGDET_EXE + "' '" + bag + "' '" + ds + "/detections.csv' '" + det_bag + "'",
              dir.file("bagdet.log")) == 0);
  REQUIRE(run(exe + " run --bag '" + det_bag + "' --detections '" + ds + "/detections.csv' --odometry gt --quiet --out '" +
                  dir.file("ref") + "'",
              dir.file("ref.log")) == 0);
  const long frames = count_after(dir.read("ref/summary.json"), "\"frames\": ");
  REQUIRE(frames == 60);
  write_messy_bag(det_bag, messy_bag, 20, 10, 30, 40);

  Master master(dir.path);
  INFO(dir.read("rosmaster.log"));
  REQUIRE(master.up());
  ros::NodeHandle nh;
  MarkerCount cut_markers;
  auto sub = nh.subscribe<visualization_msgs::MarkerArray>(
      "/objslam_ros_cut/markers", 200,
      boost::function<void(const visualization_msgs::MarkerArray::ConstPtr&)>(
          [&](const visualization_msgs::MarkerArray::ConstPtr&) { cut_markers.add(); }));
  ros::AsyncSpinner spinner(1);
  spinner.start();

  auto node_args = [&](const std::string& name, std::vector<std::string> extra) {
    std::vector<std::string> a{OBJSLAM_ROS_EXE, "__name:=" + name, "_detections_topic:=/objslam/detections",
                               "_odom_frame:=world", "_queue_size:=100", "_sync_timeout:=5"};
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  // A node, once its services are up (its log in NAME.log), and the player on a bag.
  auto start_node = [&](const std::string& name, std::vector<std::string> extra) {
    auto node = std::make_unique<Child>(node_args(name, std::move(extra)), dir.file(name + ".log"));
    INFO(dir.read(name + ".log"));
    REQUIRE(ros::service::waitForService("/" + name + "/save", ros::Duration(30)));
    return node;
  };
  auto play = [&](const std::string& bag_file, const std::string& log) {
    return std::make_unique<Child>(std::vector<std::string>{ROSBAG_PLAY_EXE, "--wait-for-subscribers", "-q", bag_file},
                                   dir.file(log));
  };
  // Polls the node's ~save until it has processed `total` frames; its reply.
  auto wait_processed = [&](const std::string& name, long total) {
    std::string msg;
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (std::chrono::steady_clock::now() < end) {
      REQUIRE(call_trigger("/" + name + "/save", &msg));
      if (count_after(msg, "processed ") >= total) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return msg;
  };

  // 1. Repeated and older frames: dropped, counted, never in the map.
  {
    const auto node = start_node("objslam_ros_full", {"_out_dir:=" + dir.file("full")});
    REQUIRE(play(messy_bag, "play_messy.log")->wait_exit(120) == 0);
    const std::string msg = wait_processed("objslam_ros_full", frames);
    INFO(msg);
    CHECK(count_after(msg, "frames received ") == frames + 3);
    CHECK(count_after(msg, "processed ") == frames);
    CHECK(count_after(msg, "duplicates ") == 1);
    CHECK(count_after(msg, "out of order ") == 2);
    CHECK(count_after(msg, "dropped ") == 0);
    CHECK(count_after(msg, "lost before the node ") == 0);  // the resent frames do not move the seq count
    CHECK(count_after(msg, "without depth ") == 0);
    CHECK(count_after(msg, "without detections ") == 0);
    CHECK(count_after(msg, "without odometry ") == 0);
    std::string fin;
    REQUIRE(call_trigger("/objslam_ros_full/finish", &fin));
    CHECK(dir.read("full/map.csv") == dir.read("ref/map.csv"));
    const std::string summary = dir.read("full/summary.json");
    CHECK(count_after(summary, "\"frames_duplicate\": ") == 1);
    CHECK(count_after(summary, "\"frames_out_of_order\": ") == 2);
    CHECK(node->stop(SIGINT, 30) == 0);
    CHECK(dir.read("objslam_ros_full.log").find("repeats the newest") != std::string::npos);
  }

  // 2. SIGTERM at a random frame (drawn anew each run, printed on failure).
  std::random_device rd;
  const long k = std::uniform_int_distribution<long>(8, 40)(rd);
  INFO("SIGTERM after the node's frame " << k);
  long journalled = 0;
  {
    const auto node = start_node("objslam_ros_cut", {"_checkpoint_every:=2", "_out_dir:=" + dir.file("cut")});
    const auto player = play(det_bag, "play_cut.log");
    REQUIRE(cut_markers.wait_for(k, 60));
    CHECK(node->stop(SIGTERM, 30) == 0);
    const std::string summary = dir.read("cut/summary.json");
    INFO(summary);
    CHECK(count_after(summary, "\"signals\": ") == 1);
    CHECK(count_after(summary, "\"checkpoints\": ") >= 1);
    journalled = count_after(summary, "\"frames_processed\": ");
    CHECK(journalled >= k);
    WARN("SIGTERM after " << k << " frames: " << journalled << " of " << frames << " journalled");
    const std::string manifest = dir.read("cut/checkpoint/checkpoint.txt");
    CHECK(manifest.rfind("objslam_ros checkpoint 1\n", 0) == 0);
    CHECK(manifest.find("journal_frames " + std::to_string(journalled) + "\n") != std::string::npos);
    CHECK(manifest.find("depth 1\n") != std::string::npos);
  }
  REQUIRE(run(exe + " eval --run '" + dir.file("cut") + "' --dataset '" + ds + "' --json '" + dir.file("cut_eval.json") +
                  "' --quiet",
              dir.file("cut_eval.log")) == 0);
  CHECK(dir.read("cut_eval.log").find(": error:") == std::string::npos);
  objslam::io::Diagnostics diag;
  std::vector<objslam::io::EstObject> map;
  CHECK(objslam::io::read_map_csv(dir.file("cut/map.csv"), map, diag));
  CHECK(diag.ok());

  // 3. ~resume: the journal replayed, the whole bag played again.
  {
    const auto node = start_node("objslam_ros_resume", {"_resume:=" + dir.file("cut")});
    REQUIRE(play(det_bag, "play_resume.log")->wait_exit(120) == 0);
    const std::string msg = wait_processed("objslam_ros_resume", frames);
    INFO(msg);
    CHECK(count_after(msg, "processed ") == frames);       // the interrupted run's and this one's
    // The frames the journal has are not taken again: the checkpoint's last one
    // repeats the newest (a duplicate), the earlier ones are older.
    CHECK(count_after(msg, "duplicates ") == 1);
    CHECK(count_after(msg, "out of order ") == journalled - 1);
    CHECK(count_after(msg, "without detections ") == 0);
    CHECK(count_after(msg, "without odometry ") == 0);
    CHECK(count_after(msg, "resumes ") == 1);
    CHECK(count_after(msg, "signals ") == 1);
    std::string fin;
    REQUIRE(call_trigger("/objslam_ros_resume/finish", &fin));
    CHECK(dir.read("cut/map.csv") == dir.read("full/map.csv"));
    CHECK(dir.read("cut/map.csv") == dir.read("ref/map.csv"));
    CHECK(dir.read("cut/trajectory.txt") == dir.read("full/trajectory.txt"));
    CHECK(count_after(dir.read("cut/summary.json"), "\"frames_replayed\": ") == journalled);
    CHECK(node->stop(SIGINT, 30) == 0);
    CHECK(dir.read("objslam_ros_resume.log").find("resumed from " + dir.file("cut") + "/checkpoint/checkpoint.txt: " +
                                      std::to_string(journalled) + " frames replayed") != std::string::npos);
  }
  // A checkpoint of another program is refused with its reason.
  {
    Child bad(node_args("objslam_ros_bad", {"_resume:=" + dir.file("ref")}), dir.file("bad.log"));
    CHECK(bad.wait_exit(30) == 1);
    CHECK(dir.read("bad.log").find("~resume " + dir.file("ref") + ": ") != std::string::npos);
  }
}
