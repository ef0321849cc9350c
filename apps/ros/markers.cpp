#include "markers.hpp"

#include <algorithm>

namespace objslam::ros_node {

const char* const kEllipsoidNs = "objslam/ellipsoids";
const char* const kLabelNs = "objslam/labels";

namespace {

visualization_msgs::Marker base_marker(const char* ns, std::uint32_t id, const std::string& frame,
                                       const ros::Time& stamp) {
  visualization_msgs::Marker m;
  m.header.frame_id = frame;
  m.header.stamp = stamp;
  m.ns = ns;
  m.id = static_cast<std::int32_t>(id);
  m.frame_locked = false;
  return m;
}

}  // namespace

visualization_msgs::MarkerArray MarkerBuilder::update(const std::vector<io::MapRow>& rows, const std::string& frame,
                                                      const ros::Time& stamp) {
  visualization_msgs::MarkerArray out;
  std::set<std::uint32_t> now;
  for (const io::MapRow& r : rows) {
    now.insert(r.id);
    const auto rgb = io::label_colour(r.label);
    visualization_msgs::Marker e = base_marker(kEllipsoidNs, r.id, frame, stamp);
    // A box-shaped landmark (pipeline.box_shaped_tables) is drawn as its box: a are its half-extents.
    e.type = r.box ? visualization_msgs::Marker::CUBE : visualization_msgs::Marker::SPHERE;
    e.action = visualization_msgs::Marker::ADD;
    e.pose.position.x = r.c.x();
    e.pose.position.y = r.c.y();
    e.pose.position.z = r.c.z();
    e.pose.orientation.w = r.q.w();
    e.pose.orientation.x = r.q.x();
    e.pose.orientation.y = r.q.y();
    e.pose.orientation.z = r.q.z();
    // A SPHERE's scale is its diameter along each of its axes, a CUBE's its side lengths.
    e.scale.x = 2 * r.a.x();
    e.scale.y = 2 * r.a.y();
    e.scale.z = 2 * r.a.z();
    e.color.r = static_cast<float>(rgb[0]) / 255.0f;
    e.color.g = static_cast<float>(rgb[1]) / 255.0f;
    e.color.b = static_cast<float>(rgb[2]) / 255.0f;
    // See-through: the boxes behind and the trajectory stay visible. A
    // landmark its views do not determine (map.csv constrained = 0: its range
    // is a guess) is fainter, and its label says so.
    e.color.a = r.constrained == 0 ? 0.25f : 0.6f;
    out.markers.push_back(e);

    visualization_msgs::Marker t = base_marker(kLabelNs, r.id, frame, stamp);
    t.type = visualization_msgs::Marker::TEXT_VIEW_FACING;
    t.action = visualization_msgs::Marker::ADD;
    t.pose.position = e.pose.position;
    // Above the ellipsoid whatever its rotation: its largest semi-axis bounds it.
    t.pose.position.z += std::max({r.a.x(), r.a.y(), r.a.z()}) + 0.05;
    t.pose.orientation.w = 1;
    t.scale.z = 0.12;  // text height (m)
    t.color = e.color;
    t.color.a = 1.0f;
    t.text = r.label + " " + std::to_string(r.id) + (r.constrained == 0 ? " ?" : "");
    out.markers.push_back(t);
  }
  for (const std::uint32_t id : shown_) {
    if (now.count(id)) continue;
    for (const char* ns : {kEllipsoidNs, kLabelNs}) {
      visualization_msgs::Marker d = base_marker(ns, id, frame, stamp);
      d.action = visualization_msgs::Marker::DELETE;
      out.markers.push_back(d);
    }
    ++deleted_;
  }
  shown_ = std::move(now);
  return out;
}

visualization_msgs::MarkerArray MarkerBuilder::clear(const std::string& frame, const ros::Time& stamp) {
  visualization_msgs::MarkerArray out;
  visualization_msgs::Marker d = base_marker(kEllipsoidNs, 0, frame, stamp);
  d.action = visualization_msgs::Marker::DELETEALL;
  out.markers.push_back(d);
  shown_.clear();
  return out;
}

}  // namespace objslam::ros_node
