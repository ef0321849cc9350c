# ROS 1 from Debian 12's packages (tools/setup.sh installs them): the bag
# library (librosbag-dev: rosbag_storage) and the message headers
# (libsensor-msgs-dev, libtf2-msgs-dev). Found by path, not through the
# packages' catkin CMake configs: those pull in ament's pluginlib config,
# which runs Python modules that Debian does not package for ROS 1.
#
# Defines OBJSLAM_HAVE_ROSBAG and the target objslam_ros1_bag when all are
# present. Only the native desktop build uses them: not the core-only cross
# builds (no arm64 ROS libraries there), and not the sanitizer or fuzzer
# builds (tools/test.sh runs the ROS suites natively, where they cost least).
option(OBJSLAM_ROS "Build the ROS 1 parts (bag reader/writer) when Debian's ROS packages are installed" ON)
set(OBJSLAM_HAVE_ROSBAG OFF)
if(OBJSLAM_ROS AND NOT OBJSLAM_CORE_ONLY AND NOT OBJSLAM_SANITIZE AND NOT OBJSLAM_FUZZ)
  find_path(OBJSLAM_ROSBAG_INCLUDE rosbag/bag.h)
  find_path(OBJSLAM_SENSOR_MSGS_INCLUDE sensor_msgs/Image.h)
  find_path(OBJSLAM_TF2_MSGS_INCLUDE tf2_msgs/TFMessage.h)
  # rosbag/bag.h includes pluginlib (Debian's is the ROS 2 one, under its own
  # include folder) and what pluginlib includes.
  find_path(OBJSLAM_PLUGINLIB_INCLUDE pluginlib/class_loader.hpp PATH_SUFFIXES pluginlib)
  find_path(OBJSLAM_CLASS_LOADER_INCLUDE class_loader/class_loader.hpp PATH_SUFFIXES class_loader)
  find_path(OBJSLAM_RCUTILS_INCLUDE rcutils/shared_library.h PATH_SUFFIXES rcutils)
  find_path(OBJSLAM_RCPPUTILS_INCLUDE rcpputils/shared_library.hpp PATH_SUFFIXES rcpputils)
  find_path(OBJSLAM_AMENT_INDEX_INCLUDE ament_index_cpp/get_package_prefix.hpp PATH_SUFFIXES ament_index_cpp)
  set(_ros_libs rosbag_storage roslz4 rostime roscpp_serialization cpp_common console_bridge boost_filesystem)
  set(_ros_found TRUE)
  foreach(_v OBJSLAM_ROSBAG_INCLUDE OBJSLAM_SENSOR_MSGS_INCLUDE OBJSLAM_TF2_MSGS_INCLUDE OBJSLAM_PLUGINLIB_INCLUDE
             OBJSLAM_CLASS_LOADER_INCLUDE OBJSLAM_RCUTILS_INCLUDE OBJSLAM_RCPPUTILS_INCLUDE OBJSLAM_AMENT_INDEX_INCLUDE)
    if(NOT ${_v})
      set(_ros_found FALSE)
    endif()
  endforeach()
  set(_ros_lib_paths)
  foreach(_l ${_ros_libs})
    find_library(OBJSLAM_LIB_${_l} ${_l})
    if(NOT OBJSLAM_LIB_${_l})
      set(_ros_found FALSE)
    endif()
    list(APPEND _ros_lib_paths ${OBJSLAM_LIB_${_l}})
  endforeach()
  if(_ros_found)
    set(OBJSLAM_HAVE_ROSBAG ON)
    add_library(objslam_ros1_bag INTERFACE)
    # SYSTEM: the project's -Wshadow -Werror are not for ROS's and boost's headers.
    target_include_directories(objslam_ros1_bag SYSTEM INTERFACE ${OBJSLAM_ROSBAG_INCLUDE} ${OBJSLAM_SENSOR_MSGS_INCLUDE}
      ${OBJSLAM_TF2_MSGS_INCLUDE} ${OBJSLAM_PLUGINLIB_INCLUDE} ${OBJSLAM_CLASS_LOADER_INCLUDE} ${OBJSLAM_RCUTILS_INCLUDE}
      ${OBJSLAM_RCPPUTILS_INCLUDE} ${OBJSLAM_AMENT_INDEX_INCLUDE})
    target_link_libraries(objslam_ros1_bag INTERFACE ${_ros_lib_paths})
    message(STATUS "ROS 1 bags: yes (sim/rosbag, objslam run --bag, objslam synth --bag)")
  else()
    message(STATUS "ROS 1 bags: no (install librosbag-dev libsensor-msgs-dev libtf2-msgs-dev: tools/setup.sh)")
  endif()
endif()
