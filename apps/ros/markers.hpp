#pragma once
// The map as RViz markers (visualization_msgs/MarkerArray), apart from the
// node so that the suites check it without a ROS master (tests/ros).
//
// Each confirmed landmark is two markers with its id: an ellipsoid (namespace
// "objslam/ellipsoids", a SPHERE scaled to the quadric's diameters 2 a_i and
// rotated by its R, so that it is the quadric itself; a CUBE of side 2 a_i
// for a box-shaped landmark, pipeline.box_shaped_tables) and a TEXT label
// ("objslam/labels", "chair 12" above the ellipsoid). Colours per class are
// io::label_colour's, the colours of map.ply. A landmark that was there in the
// previous array and is not now (merged into another, or pruned) gets a
// DELETE for both markers, so that RViz never shows a landmark the map no
// longer has.
#include <visualization_msgs/MarkerArray.h>

#include <cstdint>
#include <set>
#include <string>
#include <vector>

#include "objslam/io/writers.hpp"

namespace objslam::ros_node {

extern const char* const kEllipsoidNs;
extern const char* const kLabelNs;

class MarkerBuilder {
 public:
  /// The markers of `rows` (io::map_rows: confirmed landmarks) in `frame`
  /// at `stamp`, plus the DELETEs of the ids published last time and absent now.
  visualization_msgs::MarkerArray update(const std::vector<io::MapRow>& rows, const std::string& frame,
                                         const ros::Time& stamp);
  /// After a reset: one DELETEALL (every marker of the node goes), nothing remembered.
  visualization_msgs::MarkerArray clear(const std::string& frame, const ros::Time& stamp);
  /// Landmarks deleted so far (merged or pruned after being shown).
  std::uint64_t deleted() const { return deleted_; }

 private:
  std::set<std::uint32_t> shown_;
  std::uint64_t deleted_ = 0;
};

}  // namespace objslam::ros_node
