// objslam_ros: the ROS 1 node (node.hpp; docs/ROS.md, "The node").
//   rosrun objslam_ros objslam_ros _detections_topic:=/detections _odom_frame:=world
// Exit status: 0 after a clean shutdown (SIGINT, SIGTERM, rosnode kill),
// 2 for a bad parameter, 1 when the node cannot start or save. At shutdown:
// a checkpoint (~checkpoint_every > 0) of the map as the frames left it,
// then the final solve and the outputs (~save_on_exit).
#include <ros/ros.h>

#include <csignal>
#include <cstdio>

#include "node.hpp"

namespace {
// SIGINT (roscpp's own handler is not installed) and SIGTERM (a supervisor,
// `kill`) end the node the same way, so that the map is saved on either;
// ros::requestShutdown only sets a flag, as roscpp's handler does.
volatile std::sig_atomic_t g_signal = 0;
void on_signal(int) {
  g_signal = 1;
  ros::requestShutdown();
}
}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "objslam_ros", ros::init_options::NoSigintHandler);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  ros::NodeHandle nh, pnh("~");
  objslam::ros_node::NodeOptions options;
  std::string error;
  if (!objslam::ros_node::read_options(pnh, &options, &error)) {
    std::fprintf(stderr, "objslam_ros: %s\n", error.c_str());
    return 2;
  }
  const bool save_on_exit = options.save_on_exit;
  objslam::ros_node::Node node(nh, pnh, std::move(options));
  if (!node.start(&error)) {
    std::fprintf(stderr, "objslam_ros: %s\n", error.c_str());
    return 1;
  }
  ros::spin();
  node.stop();
  if (g_signal) node.note_signal();
  int status = 0;
  {
    std::string message;
    const bool ok = node.checkpoint_now(&message);
    std::fprintf(ok ? stdout : stderr, "objslam_ros: %s\n", message.c_str());
    if (!ok) status = 1;
  }
  if (save_on_exit) {
    std::string message;
    const bool ok = node.finish_and_save(&message);
    std::fprintf(ok ? stdout : stderr, "objslam_ros: %s\n", message.c_str());
    // Nothing processed is not a failure of the node (no frame came).
    if (!ok && node.counters().frames_processed > 0) status = 1;
    if (ok) return status;  // the message ends with the summary line
  }
  std::printf("%s\n", node.summary_line().c_str());
  return status;
}
