// objslam_ros_bag_detections IN.bag DETECTIONS.csv OUT.bag [--topic T] [--image-topic T]
//                            [--odometry TOPIC:PARENT:CHILD]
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
// --odometry TOPIC:PARENT:CHILD also writes each /tf transform PARENT -> CHILD
// (e.g. world:openni_camera, the motion capture of a TUM bag) as
// nav_msgs/Odometry on TOPIC, at its stamp, so that the node's ~odometry topic
// input can be tried on the same bag (frame names compared without a leading '/').
//
// Exit status: 0, 2 for a usage error, 1 when a file cannot be read or written.
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <nav_msgs/Odometry.h>
#include <sensor_msgs/Image.h>
#include <tf2_msgs/TFMessage.h>

#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "objslam/io/detections.hpp"
#include "objslam/io/diag.hpp"
#include "objslam_msgs/Detection2DArray.h"

namespace {

std::string strip_slash(const std::string& f) {
  std::size_t i = 0;
  while (i < f.size() && f[i] == '/') ++i;
  return f.substr(i);
}

std::int64_t stamp_ns(const ros::Time& t) {
  return static_cast<std::int64_t>(t.sec) * 1'000'000'000 + static_cast<std::int64_t>(t.nsec);
}

int usage(const char* why) {
  std::fprintf(stderr,
               "objslam_ros_bag_detections: %s\n"
               "usage: objslam_ros_bag_detections IN.bag DETECTIONS.csv OUT.bag [--topic /objslam/detections] "
               "[--image-topic /camera/rgb/image_color] [--odometry TOPIC:PARENT:CHILD]\n",
               why);
  return 2;
}


using RowsPerImage = std::map<std::int64_t, std::vector<const objslam::io::DetectionRow*>>;

struct Options {
  std::vector<std::string> pos;  ///< IN.bag DETECTIONS.csv OUT.bag
  std::string topic = "/objslam/detections", image_topic = "/camera/rgb/image_color";
  std::string odom_topic, odom_parent, odom_child;  ///< --odometry TOPIC:PARENT:CHILD
};

/// The command line into *o; "" or what is wrong with it.
std::string parse_options(int argc, char** argv, Options* o) {
  std::string odometry;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if ((a == "--topic" || a == "--image-topic" || a == "--odometry") && i + 1 < argc) {
      (a == "--topic" ? o->topic : a == "--image-topic" ? o->image_topic : odometry) = argv[++i];
    } else if (a.rfind("--", 0) == 0) {
      return "unknown option " + a;
    } else {
      o->pos.push_back(a);
    }
  }
  if (o->pos.size() != 3) return "needs IN.bag DETECTIONS.csv OUT.bag";
  if (odometry.empty()) return "";
  const std::size_t c1 = odometry.find(':'), c2 = odometry.find(':', c1 == std::string::npos ? 0 : c1 + 1);
  if (c1 == std::string::npos || c2 == std::string::npos || c1 == 0 || c2 == c1 + 1 || c2 + 1 == odometry.size())
    return "--odometry wants TOPIC:PARENT:CHILD";
  o->odom_topic = odometry.substr(0, c1);
  o->odom_parent = strip_slash(odometry.substr(c1 + 1, c2 - c1 - 1));
  o->odom_child = strip_slash(odometry.substr(c2 + 1));
  return "";
}

/// Each row to the image nearest to it within 0.02 s (as the bag reader matches
/// detections.csv); the rows without one are counted in *unmatched.
RowsPerImage match_rows(const std::vector<objslam::io::DetectionRow>& rows, const std::vector<std::int64_t>& images,
                        std::size_t* unmatched) {
  RowsPerImage per_image;
  for (const auto& r : rows) {
    std::int64_t best = -1, best_dt = 20'000'000;
    for (const std::int64_t t : images) {
      const std::int64_t dt = std::llabs(t - r.t_ns);
      if (dt < best_dt) best_dt = dt, best = t;
    }
    if (best < 0) {
      ++*unmatched;
      continue;
    }
    per_image[best].push_back(&r);
  }
  return per_image;
}

/// The /tf message's PARENT -> CHILD transforms as nav_msgs/Odometry on the odometry topic; how many.
std::size_t write_odometry(const Options& o, const rosbag::MessageInstance& m, rosbag::Bag& out) {
  // tf/tfMessage (TUM) and tf2_msgs/TFMessage are one definition (the same md5).
  const auto tf = m.instantiate<tf2_msgs::TFMessage>();
  if (!tf) return 0;
  std::size_t n = 0;
  for (const auto& t : tf->transforms) {
    if (strip_slash(t.header.frame_id) != o.odom_parent || strip_slash(t.child_frame_id) != o.odom_child) continue;
    nav_msgs::Odometry od;
    od.header = t.header;
    od.child_frame_id = t.child_frame_id;
    od.pose.pose.position.x = t.transform.translation.x;
    od.pose.pose.position.y = t.transform.translation.y;
    od.pose.pose.position.z = t.transform.translation.z;
    od.pose.pose.orientation = t.transform.rotation;
    out.write(o.odom_topic, m.getTime(), od);
    ++n;
  }
  return n;
}

/// The image's detections message, at the image's bag time.
void write_detections(const Options& o, const rosbag::MessageInstance& m, const sensor_msgs::Image& img,
                      RowsPerImage& per_image, rosbag::Bag& out) {
  objslam_msgs::Detection2DArray msg;
  msg.header = img.header;
  for (const objslam::io::DetectionRow* r : per_image[stamp_ns(img.header.stamp)]) {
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
  out.write(o.topic, m.getTime(), msg);
}

/// IN.bag copied to OUT.bag with the detections (and odometry) added; the exit status.
int copy_bag(const Options& o, const std::vector<objslam::io::DetectionRow>& rows) {
  rosbag::Bag in(o.pos[0], rosbag::bagmode::Read);
  std::vector<std::int64_t> images;
  {
    rosbag::View v(in, rosbag::TopicQuery(o.image_topic));
    for (const rosbag::MessageInstance& m : v) {
      const auto img = m.instantiate<sensor_msgs::Image>();
      if (img) images.push_back(stamp_ns(img->header.stamp));
    }
  }
  if (images.empty()) {
    std::fprintf(stderr, "objslam_ros_bag_detections: %s: no sensor_msgs/Image on %s\n", o.pos[0].c_str(),
                 o.image_topic.c_str());
    return 1;
  }
  std::size_t unmatched = 0, odometry_written = 0;
  RowsPerImage per_image = match_rows(rows, images, &unmatched);
  rosbag::Bag out(o.pos[2], rosbag::bagmode::Write);
  rosbag::View all(in);
  for (const rosbag::MessageInstance& m : all) {
    out.write(m.getTopic(), m.getTime(), m, m.getConnectionHeader());
    if (!o.odom_topic.empty() && m.getTopic() == "/tf") odometry_written += write_odometry(o, m, out);
    if (m.getTopic() != o.image_topic) continue;
    const auto img = m.instantiate<sensor_msgs::Image>();
    if (img) write_detections(o, m, *img, per_image, out);
  }
  out.close();
  if (!o.odom_topic.empty()) {
    std::printf("objslam_ros_bag_detections: %zu odometry messages (%s -> %s) on %s\n", odometry_written,
                o.odom_parent.c_str(), o.odom_child.c_str(), o.odom_topic.c_str());
    if (odometry_written == 0) {
      std::fprintf(stderr, "objslam_ros_bag_detections: no /tf transform %s -> %s for --odometry\n",
                   o.odom_parent.c_str(), o.odom_child.c_str());
      return 1;
    }
  }
  std::printf("objslam_ros_bag_detections: %zu detections on %zu images written to %s (%s)%s\n",
              rows.size() - unmatched, images.size(), o.pos[2].c_str(), o.topic.c_str(),
              unmatched ? (", " + std::to_string(unmatched) + " rows with no image within 0.02 s left out").c_str()
                        : "");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  const std::string why = parse_options(argc, argv, &o);
  if (!why.empty()) return usage(why.c_str());
  objslam::io::Diagnostics diag;
  std::vector<objslam::io::DetectionRow> rows;
  if (!objslam::io::read_detections_csv(o.pos[1], objslam::io::DetectionReadOptions{}, rows, diag) || !diag.ok()) {
    diag.print();
    return 1;
  }
  diag.print();
  // rosbag reports a bad bag by throwing.
  try {
    return copy_bag(o, rows);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "objslam_ros_bag_detections: %s\n", e.what());
    return 1;
  }
}
