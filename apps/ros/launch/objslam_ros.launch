<launch>
  <!-- objslam_ros and RViz showing its map (docs/ROS.md, "The node").
       With a TUM bag and a detections topic:
         roslaunch objslam_ros objslam_ros.launch odom_frame:=world detections_topic:=/objslam/detections
       With a robot (odometry on /odom, the ONNX detector):
         roslaunch objslam_ros objslam_ros.launch odometry:=topic model:=yolov8n.onnx classes:=coco.names
       Continuing from the last checkpoint of a former run's out_dir (the outputs go there too):
         roslaunch objslam_ros objslam_ros.launch ... resume:=DIR out_dir:=DIR
       The package is found with ROS_PACKAGE_PATH=BUILD/ros (the build puts it there). -->
  <arg name="image_topic" default="/camera/rgb/image_color"/>
  <arg name="depth_topic" default="/camera/depth/image"/>
  <arg name="camera_info_topic" default="/camera/rgb/camera_info"/>
  <arg name="imu_topic" default="/imu"/>
  <arg name="odometry" default="tf"/>
  <arg name="odom_frame" default="odom"/>
  <arg name="odom_topic" default="/odom"/>
  <arg name="camera_frame" default=""/>
  <arg name="map_frame" default="map"/>
  <arg name="detections_topic" default=""/>
  <arg name="model" default=""/>
  <arg name="classes" default=""/>
  <arg name="priors" default="full"/>
  <arg name="params" default=""/>
  <arg name="out_dir" default="$(optenv HOME /tmp)/objslam_ros_out"/>
  <arg name="checkpoint_every" default="10"/>
  <arg name="resume" default=""/>
  <arg name="rviz" default="true"/>

  <node pkg="objslam_ros" type="objslam_ros" name="objslam_ros" output="screen" required="true">
    <param name="image_topic" type="str" value="$(arg image_topic)"/>
    <param name="depth_topic" type="str" value="$(arg depth_topic)"/>
    <param name="camera_info_topic" type="str" value="$(arg camera_info_topic)"/>
    <param name="imu_topic" type="str" value="$(arg imu_topic)"/>
    <param name="odometry" type="str" value="$(arg odometry)"/>
    <param name="odom_frame" type="str" value="$(arg odom_frame)"/>
    <param name="odom_topic" type="str" value="$(arg odom_topic)"/>
    <param name="camera_frame" type="str" value="$(arg camera_frame)"/>
    <param name="map_frame" type="str" value="$(arg map_frame)"/>
    <param name="detections_topic" type="str" value="$(arg detections_topic)"/>
    <param name="model" type="str" value="$(arg model)"/>
    <param name="classes" type="str" value="$(arg classes)"/>
    <param name="priors" type="str" value="$(arg priors)"/>
    <param name="params" type="str" value="$(arg params)"/>
    <param name="out_dir" type="str" value="$(arg out_dir)"/>
    <param name="checkpoint_every" type="int" value="$(arg checkpoint_every)"/>
    <param name="resume" type="str" value="$(arg resume)"/>
  </node>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find objslam_ros)/rviz/objslam.rviz"/>
</launch>
