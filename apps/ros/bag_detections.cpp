// objslam_ros_bag_detections IN.bag DETECTIONS.csv OUT.bag [--topic T] [--image-topic T]
//
// A copy of a bag with a detections.csv (docs/FORMATS.md) added as the node's
// detections topic (objslam_msgs/Detection2DArray, default
// /objslam/detections): one message per image of the image topic, stamped
// with the image's header.stamp and recorded at the image's bag time, holding
// the rows matched to that image as `objslam run --bag --detections` matches
// them (each row to the nearest image within 0.02 s). Playing OUT.bag to
// objslam_ros with ~detections_topic then gives the node the detections that
// `objslam run` gives the System (tests/ros; docs/ROS.md).
//
// Exit status: 0, 2 for a usage error, 1 when a file cannot be read or written.
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/Image.h>

#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "objslam/io/detections.hpp"
#include "objslam/io/diag.hpp"
#include "objslam_msgs/Detection2DArray.h"

namespace {

std::int64_t stamp_ns(const ros::Time& t) {
  return static_cast<std::int64_t>(t.sec) * 1'000'000'000 + static_cast<std::int64_t>(t.nsec);
}

int usage(const char* why) {
  std::fprintf(stderr,
               "objslam_ros_bag_detections: %s\n"
               "usage: objslam_ros_bag_detections IN.bag DETECTIONS.csv OUT.bag [--topic /objslam/detections] "
               "[--image-topic /camera/rgb/image_color]\n",
               why);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> pos;
  std::string topic = "/objslam/detections", image_topic = "/camera/rgb/image_color";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if ((a == "--topic" || a == "--image-topic") && i + 1 < argc) {
      (a == "--topic" ? topic : image_topic) = argv[++i];
    } else if (a.rfind("--", 0) == 0) {
      return usage(("unknown option " + a).c_str());
    } else {
      pos.push_back(a);
    }
  }
  if (pos.size() != 3) return usage("needs IN.bag DETECTIONS.csv OUT.bag");

  objslam::io::Diagnostics diag;
  std::vector<objslam::io::DetectionRow> rows;
  if (!objslam::io::read_detections_csv(pos[1], objslam::io::DetectionReadOptions{}, rows, diag) || !diag.ok()) {
    diag.print();
    return 1;
  }
  diag.print();
  try {
    rosbag::Bag in(pos[0], rosbag::bagmode::Read);
    // The image stamps first: each row goes to its nearest image within 0.02 s.
    std::vector<std::int64_t> images;
    {
      rosbag::View v(in, rosbag::TopicQuery(image_topic));
      for (const rosbag::MessageInstance& m : v) {
        const auto img = m.instantiate<sensor_msgs::Image>();
        if (img) images.push_back(stamp_ns(img->header.stamp));
      }
    }
    if (images.empty()) {
      std::fprintf(stderr, "objslam_ros_bag_detections: %s: no sensor_msgs/Image on %s\n", pos[0].c_str(),
                   image_topic.c_str());
      return 1;
    }
    std::map<std::int64_t, std::vector<const objslam::io::DetectionRow*>> per_image;
    std::size_t unmatched = 0;
    for (const auto& r : rows) {
      std::int64_t best = -1, best_dt = 20'000'000;
      for (const std::int64_t t : images) {
        const std::int64_t dt = std::llabs(t - r.t_ns);
        if (dt < best_dt) best_dt = dt, best = t;
      }
      if (best < 0) {
        ++unmatched;
        continue;
      }
      per_image[best].push_back(&r);
    }
    rosbag::Bag out(pos[2], rosbag::bagmode::Write);
    rosbag::View all(in);
    for (const rosbag::MessageInstance& m : all) {
      out.write(m.getTopic(), m.getTime(), m, m.getConnectionHeader());
      if (m.getTopic() != image_topic) continue;
      const auto img = m.instantiate<sensor_msgs::Image>();
      if (!img) continue;
      objslam_msgs::Detection2DArray msg;
      msg.header = img->header;
      for (const objslam::io::DetectionRow* r : per_image[stamp_ns(img->header.stamp)]) {
        objslam_msgs::Detection2D d;
        d.label = r->label;
        d.score = r->score;
        d.x_min = r->box[0];
        d.y_min = r->box[1];
        d.x_max = r->box[2];
        d.y_max = r->box[3];
        d.instance = r->instance;
        msg.detections.push_back(d);
      }
      out.write(topic, m.getTime(), msg);
    }
    out.close();
    std::printf("objslam_ros_bag_detections: %zu detections on %zu images written to %s (%s)%s\n",
                rows.size() - unmatched, images.size(), pos[2].c_str(), topic.c_str(),
                unmatched ? (", " + std::to_string(unmatched) + " rows with no image within 0.02 s left out").c_str()
                          : "");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "objslam_ros_bag_detections: %s\n", e.what());
    return 1;
  }
  return 0;
}
