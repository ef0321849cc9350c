<?xml version="1.0"?>
<!-- Only so that roslaunch and rosrun find the node, its launch file and its
     RViz config (the build copies this folder's launch/ and rviz/ beside the
     binary: BUILD/ros/objslam_ros, on ROS_PACKAGE_PATH). It is not built with
     catkin: the project's CMake builds it (docs/ROS.md). -->
<package format="2">
  <name>objslam_ros</name>
  <version>0.1.0</version>
  <description>objslam's ROS 1 node: object-level SLAM with quadric landmarks</description>
  <maintainer email="objslam@example.invalid">objslam</maintainer>
  <license>BSD</license>
  <buildtool_depend>cmake</buildtool_depend>
  <depend>roscpp</depend>
  <depend>sensor_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>tf2_ros</depend>
  <depend>std_srvs</depend>
</package>
