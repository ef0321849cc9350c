#pragma once
// sensor_msgs/Image to the replay's image types, as the bag reader decodes
// its images (rosbag.hpp): colour rgb8, bgr8 or mono8; depth 32FC1 metres or
// 16UC1 millimetres to TUM's 16-bit units, 5000 per metre (kBagDepthScale).
// The ROS node (apps/ros) decodes the images it receives with these, so that
// a frame from a topic and the same frame read from a bag are the same pixels.
// Unlike rosbag.hpp this header names a ROS type: its users need the message
// include paths (objslam_ros1_bag).
#include <sensor_msgs/Image.h>

#include <string>

#include "objslam/sim/replay.hpp"

namespace objslam::sim {

/// Metres per depth unit of a decoded depth image (TUM's 5000 units per metre).
constexpr double kBagMetresPerUnit = 1.0 / 5000.0;

/// False with err for an unsupported encoding or rows that do not fit the data.
bool decode_colour_image(const sensor_msgs::Image& msg, ColourImage& out, std::string& err);
/// 32FC1: lround(m * 5000), 0 for NaN, <= 0 and beyond 65535 units; 16UC1 / mono16: 5 x mm.
bool decode_depth_image(const sensor_msgs::Image& msg, DepthImage& out, std::string& err);

}  // namespace objslam::sim
