// objslam_ros through faults of its inputs (issue 16 item 4, the node's part),
// on a 3 s synthetic bag played in three pieces by rosbag's player:
//   1. the first second, everything;
//   2. after a pause of 1 s (the camera stops: no message at all), 1.3-1.9 s
//      without /tf: images, depth and detections come, the odometry does not
//      (stale; tf2 would interpolate across the gap, the node must not);
//   3. from 2.0 s to the end, everything again.
// The node goes on through all of it and counts what happened: a camera stall,
// frames without odometry (the core holds them and bridges the gap when the
// odometry is back), frames the player skipped (header.seq jumps); no frame it
// received is dropped or left unprocessed. SIGTERM then ends it with a
// map.csv that io's reader reads and a summary.json with the counters.
// Then a second node whose detector is made slower than the camera (~fault)
// must drop and count frames, never block its callbacks, and catch up.
#include <catch2/catch.hpp>

#include "io_test_util.hpp"
#include "objslam/io/map_csv.hpp"
#include "ros_test_util.hpp"


using objslam::test_io::TempDir;
using objslam::test_ros::Child;
using objslam::test_ros::count_after;
using objslam::test_ros::Master;
using objslam::test_ros::call_trigger;
using objslam::test_ros::run;


TEST_CASE("objslam_ros goes on through a camera stop, stale odometry and a slow detector, and counts them") {
  TempDir dir;
  const std::string ds = dir.file("ds"), bag = dir.file("ds.bag"), det_bag = dir.file("det.bag");
  REQUIRE(run(std::string("'") + OBJSLAM_EXE + "' synth --scene tiny --seed 3 --frames 90 --quiet --out '" + ds +
                  "' --bag '" + bag + "'",
              dir.file("synth.log")) == 0);
  REQUIRE(run(std::string("'") + OBJSLAM_ROS_BAGDET_EXE + "' '" + bag + "' '" + ds + "/detections.csv' '" + det_bag +
                  "'",
              dir.file("bagdet.log")) == 0);

  Master master(dir.path);
  REQUIRE(master.up());
  ros::NodeHandle nh;
  ros::AsyncSpinner spinner(1);
  spinner.start();
  // Bad parameters: one clear line and a non-zero exit, before anything runs (a
  // name each: private parameters stay on the master after their node).
  {
    Child bad({OBJSLAM_ROS_EXE, "__name:=bad1", "_detections_topic:=/d", "_odometry:=gps"}, dir.file("bad1.log"));
    CHECK(bad.wait_exit(30) == 2);
    CHECK(dir.read("bad1.log").find("~odometry must be tf, topic or none (got 'gps')") != std::string::npos);
    Child nodet({OBJSLAM_ROS_EXE, "__name:=bad2"}, dir.file("bad2.log"));
    CHECK(nodet.wait_exit(30) == 2);
    CHECK(dir.read("bad2.log").find("no detections: give ~model") != std::string::npos);
    Child model({OBJSLAM_ROS_EXE, "__name:=bad3", "_model:=" + dir.file("none.onnx")}, dir.file("bad3.log"));
    CHECK(model.wait_exit(30) == 1);
    CHECK(dir.read("bad3.log").find("cannot load the detector") != std::string::npos);
    Child param({OBJSLAM_ROS_EXE, "__name:=bad4", "_detections_topic:=/d", "_params:=no.such.param=1"},
                dir.file("bad4.log"));
    CHECK(param.wait_exit(30) == 2);
    CHECK(dir.read("bad4.log").find("~params: --param no.such.param: unknown parameter") != std::string::npos);
  }

  Child node({OBJSLAM_ROS_EXE, "__name:=objslam_ros", "_detections_topic:=/objslam/detections", "_odom_frame:=world",
              "_queue_size:=64", "_sync_timeout:=0.1", "_out_dir:=" + dir.file("node")},
             dir.file("node.log"));
  INFO(dir.read("node.log"));
  REQUIRE(ros::service::waitForService("/objslam_ros/save", ros::Duration(30)));

  const std::string play = ROSBAG_PLAY_EXE;
  {
    Child a({play, "--wait-for-subscribers", "-q", "-u", "1.0", det_bag}, dir.file("play1.log"));
    REQUIRE(a.wait_exit(60) == 0);
  }
  std::this_thread::sleep_for(std::chrono::seconds(1));
  {
    Child b({play, "--wait-for-subscribers", "-q", "-s", "1.3", "-u", "0.6", det_bag, "--topics",
             "/camera/rgb/image_color", "/camera/depth/image", "/camera/rgb/camera_info", "/imu", "/objslam/detections"},
            dir.file("play2.log"));
    REQUIRE(b.wait_exit(60) == 0);
  }
  std::this_thread::sleep_for(std::chrono::seconds(1));
  {
    Child c({play, "--wait-for-subscribers", "-q", "-s", "2.0", det_bag}, dir.file("play3.log"));
    REQUIRE(c.wait_exit(60) == 0);
  }
  REQUIRE(node.running());

  std::string msg;
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (std::chrono::steady_clock::now() < end) {
    REQUIRE(call_trigger("/objslam_ros/save", &msg));
    const long received = count_after(msg, "frames received ");
    if (received > 0 && count_after(msg, "processed ") == received) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  INFO(msg);
  const long received = count_after(msg, "frames received ");
  // 90 frames less the 0.3 s (9 frames) and 0.1 s (2 or 3) the player skipped.
  CHECK(received >= 76);
  CHECK(received <= 80);
  CHECK(count_after(msg, "processed ") == received);
  CHECK(count_after(msg, "dropped ") == 0);
  CHECK(count_after(msg, "camera stalls ") == 2);  // before piece 2 and before piece 3
  CHECK(count_after(msg, "lost before the node ") == 90 - received);
  // Piece 2's ~18 frames have no odometry (the first ones wait for it, the rest see it stale).
  CHECK(count_after(msg, "without odometry ") >= 15);
  CHECK(count_after(msg, "without odometry ") <= 20);
  CHECK(count_after(msg, "without depth ") == 0);
  CHECK(count_after(msg, "without detections ") == 0);

  // SIGTERM: the node ends cleanly with its outputs complete.
  CHECK(node.stop(SIGTERM, 20) == 0);
  objslam::io::Diagnostics diag;
  std::vector<objslam::io::EstObject> map;
  CHECK(objslam::io::read_map_csv(dir.file("node/map.csv"), map, diag));
  CHECK(diag.ok());
  CHECK(map.size() >= 1);
  const std::string summary = dir.read("node/summary.json");
  INFO(summary);
  CHECK(count_after(summary, "\"core_odometry_gaps\": ") == 1);
  CHECK(count_after(summary, "\"core_gaps_bridged\": ") == 1);
  CHECK(count_after(summary, "\"core_frames_held\": ") == count_after(msg, "without odometry "));
  CHECK(dir.read("node.log").find("silent for") != std::string::npos);

  // A detector slower than the camera (~fault: hal/fault_injection.hpp's slow
  // events, slept for real): detector calls 10 and 11 take 0.5 s longer each,
  // a second in which ~30 frames arrive at a queue of 2. The callbacks go on
  // taking frames, the oldest waiting ones are dropped and counted, every
  // frame is either processed or dropped, and the node keeps up afterwards.
  // (The same master: roscpp cannot be started twice in one process.)
  {
    Child bad({OBJSLAM_ROS_EXE, "__name:=bad5", "_detections_topic:=/d", "_fault:=stall:3:2"}, dir.file("bad5.log"));
    CHECK(bad.wait_exit(30) == 2);
    CHECK(dir.read("bad5.log").find("~fault: the node injects detector delays only") != std::string::npos);
  }
  Child slow({OBJSLAM_ROS_EXE, "__name:=objslam_ros_slow", "_detections_topic:=/objslam/detections",
              "_odom_frame:=world", "_fault:=slow:10:500,slow:11:500", "_checkpoint_every:=0",
              "_out_dir:=" + dir.file("slow")},
             dir.file("slow.log"));
  INFO(dir.read("slow.log"));
  REQUIRE(ros::service::waitForService("/objslam_ros_slow/save", ros::Duration(30)));
  {
    Child d({play, "--wait-for-subscribers", "-q", det_bag}, dir.file("play4.log"));
    REQUIRE(d.wait_exit(60) == 0);
  }
  const auto end2 = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (std::chrono::steady_clock::now() < end2) {
    REQUIRE(call_trigger("/objslam_ros_slow/save", &msg));
    if (count_after(msg, "processed ") + count_after(msg, "dropped ") >= 90) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  INFO(msg);
  CHECK(count_after(msg, "frames received ") == 90);
  CHECK(count_after(msg, "processed ") + count_after(msg, "dropped ") == 90);
  CHECK(count_after(msg, "dropped ") >= 20);
  CHECK(count_after(msg, "processed ") >= 40);
  WARN("slow detector: " << msg);
  CHECK(slow.stop(SIGINT, 20) == 0);
  // Checkpoints off: none written, not even at shutdown (the outputs are).
  CHECK(count_after(dir.read("slow/summary.json"), "\"checkpoints\": ") == 0);
  CHECK(dir.read("slow/checkpoint/checkpoint.txt").empty());
  CHECK(dir.read("slow.log").find("no checkpoint (~checkpoint_every 0)") != std::string::npos);
  CHECK(dir.read("slow.log").find("frames dropped so far (processing slower than input)") != std::string::npos);
}
