// The node's markers (apps/ros/markers.hpp) without a ROS master: one
// ellipsoid and one label per landmark, scaled by the semi-axes and rotated
// as the quadric, class colours of map.ply, and DELETEs for landmarks that a
// merge or a prune took out of the map.
#include <catch2/catch.hpp>

#include "markers.hpp"

using objslam::io::MapRow;
using objslam::ros_node::MarkerBuilder;
using visualization_msgs::Marker;

namespace {
MapRow row(std::uint32_t id, const char* label, double x) {
  MapRow r;
  r.id = id;
  r.label = label;
  r.c = objslam::Vec3(x, 2, 0.5);
  r.a = objslam::Vec3(0.3, 0.2, 0.1);
  r.q = Eigen::Quaterniond(Eigen::AngleAxisd(0.4, objslam::Vec3::UnitZ()));
  return r;
}
}  // namespace

TEST_CASE("markers: an ellipsoid and a label per landmark, DELETE when it leaves the map") {
  MarkerBuilder b;
  const ros::Time stamp(5, 0);
  auto a = b.update({row(3, "chair", 1), row(7, "tv", -1)}, "map", stamp);
  REQUIRE(a.markers.size() == 4);
  const Marker& e = a.markers[0];
  CHECK(e.ns == objslam::ros_node::kEllipsoidNs);
  CHECK(e.id == 3);
  CHECK(e.type == Marker::SPHERE);
  CHECK(e.action == Marker::ADD);
  CHECK(e.header.frame_id == "map");
  CHECK(e.pose.position.x == 1);
  // A sphere marker's scale is its diameter: twice the semi-axes.
  CHECK(e.scale.x == Approx(0.6));
  CHECK(e.scale.y == Approx(0.4));
  CHECK(e.scale.z == Approx(0.2));
  CHECK(e.pose.orientation.z == Approx(std::sin(0.2)));
  CHECK(e.pose.orientation.w == Approx(std::cos(0.2)));
  const auto rgb = objslam::io::label_colour("chair");
  CHECK(e.color.r == Approx(rgb[0] / 255.0));
  const Marker& t = a.markers[1];
  CHECK(t.type == Marker::TEXT_VIEW_FACING);
  CHECK(t.ns == objslam::ros_node::kLabelNs);
  CHECK(t.text == "chair 3");
  CHECK(t.pose.position.z > e.pose.position.z + 0.3);
  CHECK(a.markers[2].color.r != e.color.r);  // another class, another colour

  // Landmark 3 merged into 7 (or pruned): both its markers are deleted, once.
  auto m = b.update({row(7, "tv", -1)}, "map", stamp);
  REQUIRE(m.markers.size() == 4);
  CHECK(m.markers[2].action == Marker::DELETE);
  CHECK(m.markers[2].id == 3);
  CHECK(m.markers[2].ns == objslam::ros_node::kEllipsoidNs);
  CHECK(m.markers[3].action == Marker::DELETE);
  CHECK(m.markers[3].ns == objslam::ros_node::kLabelNs);
  CHECK(b.deleted() == 1);
  CHECK(b.update({row(7, "tv", -1)}, "map", stamp).markers.size() == 2);

  // A box-shaped landmark is its box.
  MapRow box = row(9, "dining table", 0);
  box.box = true;
  const auto bx = b.update({row(7, "tv", -1), box}, "map", stamp);
  REQUIRE(bx.markers.size() == 4);
  CHECK(bx.markers[2].type == Marker::CUBE);
  CHECK(bx.markers[2].scale.x == Approx(0.6));

  // After a reset one DELETEALL, and nothing is deleted twice.
  auto c = b.clear("map", stamp);
  REQUIRE(c.markers.size() == 1);
  CHECK(c.markers[0].action == Marker::DELETEALL);
  CHECK(b.update({}, "map", stamp).markers.empty());
}

TEST_CASE("markers: a landmark its views do not determine is fainter and labelled with a '?'") {
  MarkerBuilder b;
  MapRow known = row(3, "chair", 1), guess = row(4, "cup", 2);
  known.constrained = 1;
  guess.constrained = 0;
  auto a = b.update({known, guess}, "map", ros::Time(5, 0));
  REQUIRE(a.markers.size() == 4);
  CHECK(a.markers[0].color.a == Approx(0.6));
  CHECK(a.markers[1].text == "chair 3");
  CHECK(a.markers[2].color.a < a.markers[0].color.a);
  CHECK(a.markers[3].text == "cup 4 ?");
}
