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
# objslam_ros_check(FOUND PATHS VARS... LIBS libs...): FOUND is FALSE when one
# of the cache variables VARS is not set or one of the libraries is not found;
# PATHS is the list of the libraries found (one definition for the bag and the
# node parts below).
function(objslam_ros_check found_var paths_var)
  cmake_parse_arguments(_c "" "" "VARS;LIBS" ${ARGN})
  set(_ok TRUE)
  foreach(_v ${_c_VARS})
    if(NOT ${_v})
      set(_ok FALSE)
    endif()
  endforeach()
  set(_paths)
  foreach(_l ${_c_LIBS})
    find_library(OBJSLAM_LIB_${_l} ${_l})
    if(NOT OBJSLAM_LIB_${_l})
      set(_ok FALSE)
    endif()
    list(APPEND _paths ${OBJSLAM_LIB_${_l}})
  endforeach()
  set(${found_var} ${_ok} PARENT_SCOPE)
  set(${paths_var} ${_paths} PARENT_SCOPE)
endfunction()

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
  objslam_ros_check(_ros_found _ros_lib_paths
    VARS OBJSLAM_ROSBAG_INCLUDE OBJSLAM_SENSOR_MSGS_INCLUDE OBJSLAM_TF2_MSGS_INCLUDE OBJSLAM_PLUGINLIB_INCLUDE
         OBJSLAM_CLASS_LOADER_INCLUDE OBJSLAM_RCUTILS_INCLUDE OBJSLAM_RCPPUTILS_INCLUDE OBJSLAM_AMENT_INDEX_INCLUDE
    LIBS ${_ros_libs})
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

# The ROS 1 node objslam_ros (apps/ros): roscpp, tf2_ros and the message
# headers it subscribes to and publishes (libroscpp-dev, libnav-msgs-dev,
# libvisualization-msgs-dev, libtf2-ros-dev, libstd-srvs-dev), and the
# project's own detection messages, generated here with Debian's genmsg and
# gencpp (python3-genmsg, python3-gencpp; no catkin). Found by path like the
# bag parts above; needs them (the node decodes images as the bag reader does).
# Defines OBJSLAM_HAVE_ROSNODE, the target objslam_ros1_node and the function
# objslam_ros_generate_messages.
set(OBJSLAM_HAVE_ROSNODE OFF)
if(OBJSLAM_HAVE_ROSBAG)
  find_path(OBJSLAM_ROSCPP_INCLUDE ros/ros.h)
  find_path(OBJSLAM_NAV_MSGS_INCLUDE nav_msgs/Odometry.h)
  find_path(OBJSLAM_VIS_MSGS_INCLUDE visualization_msgs/MarkerArray.h)
  find_path(OBJSLAM_TF2_ROS_INCLUDE tf2_ros/transform_listener.h)
  find_path(OBJSLAM_STD_SRVS_INCLUDE std_srvs/Trigger.h)
  # Debian's python3 (not a python3 earlier on PATH): genmsg lives in its dist-packages.
  find_program(OBJSLAM_SYSTEM_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
  find_file(OBJSLAM_GENCPP_SCRIPT gen_cpp.py PATHS /usr/lib/gencpp NO_DEFAULT_PATH)
  find_path(OBJSLAM_GENCPP_TEMPLATES msg.h.template PATHS /usr/share/gencpp NO_DEFAULT_PATH)
  find_path(OBJSLAM_STD_MSGS_MSG Header.msg PATHS /usr/share/std_msgs/msg NO_DEFAULT_PATH)
  objslam_ros_check(_node_found _node_lib_paths
    VARS OBJSLAM_ROSCPP_INCLUDE OBJSLAM_NAV_MSGS_INCLUDE OBJSLAM_VIS_MSGS_INCLUDE OBJSLAM_TF2_ROS_INCLUDE
         OBJSLAM_STD_SRVS_INCLUDE OBJSLAM_SYSTEM_PYTHON3 OBJSLAM_GENCPP_SCRIPT OBJSLAM_GENCPP_TEMPLATES OBJSLAM_STD_MSGS_MSG
    LIBS roscpp rosconsole xmlrpcpp tf2_ros tf2 boost_thread boost_system)
  if(_node_found)
    execute_process(COMMAND ${OBJSLAM_SYSTEM_PYTHON3} -c "import genmsg, gencpp" RESULT_VARIABLE _genmsg_rc OUTPUT_QUIET ERROR_QUIET)
    if(NOT _genmsg_rc EQUAL 0)
      set(_node_found FALSE)
    endif()
  endif()
  if(_node_found)
    set(OBJSLAM_HAVE_ROSNODE ON)
    add_library(objslam_ros1_node INTERFACE)
    target_include_directories(objslam_ros1_node SYSTEM INTERFACE ${OBJSLAM_ROSCPP_INCLUDE} ${OBJSLAM_NAV_MSGS_INCLUDE}
      ${OBJSLAM_VIS_MSGS_INCLUDE} ${OBJSLAM_TF2_ROS_INCLUDE} ${OBJSLAM_STD_SRVS_INCLUDE})
    target_link_libraries(objslam_ros1_node INTERFACE objslam_ros1_bag ${_node_lib_paths} pthread)
    message(STATUS "ROS 1 node: yes (apps/ros: objslam_ros)")
  else()
    message(STATUS "ROS 1 node: no (install libroscpp-dev libnav-msgs-dev libvisualization-msgs-dev libtf2-ros-dev "
                   "libstd-srvs-dev ros-std-msgs python3-genmsg python3-gencpp: tools/setup.sh)")
  endif()
endif()

# objslam_ros_generate_messages(TARGET PACKAGE MSG_DIR MSGS...): C++ headers of
# the .msg files MSG_DIR/<MSG>.msg as PACKAGE/<MSG>.h under the build folder,
# by gencpp's own script (what catkin's generate_messages runs), and an
# INTERFACE target TARGET whose users get them on their include path.
function(objslam_ros_generate_messages target package msg_dir)
  set(_out ${CMAKE_BINARY_DIR}/generated/ros/${package})
  set(_headers)
  foreach(_m ${ARGN})
    set(_h ${_out}/${_m}.h)
    # Every message of the package as a dependency: one may use another.
    set(_deps)
    foreach(_d ${ARGN})
      list(APPEND _deps ${msg_dir}/${_d}.msg)
    endforeach()
    add_custom_command(OUTPUT ${_h}
      COMMAND ${OBJSLAM_SYSTEM_PYTHON3} ${OBJSLAM_GENCPP_SCRIPT} ${msg_dir}/${_m}.msg -I${package}:${msg_dir}
              -Istd_msgs:${OBJSLAM_STD_MSGS_MSG} -p ${package} -o ${_out} -e ${OBJSLAM_GENCPP_TEMPLATES}
      DEPENDS ${_deps} ${OBJSLAM_GENCPP_SCRIPT}
      COMMENT "gencpp: ${package}/${_m}.msg" VERBATIM)
    list(APPEND _headers ${_h})
  endforeach()
  add_custom_target(${target}_gen DEPENDS ${_headers})
  add_library(${target} INTERFACE)
  add_dependencies(${target} ${target}_gen)
  target_include_directories(${target} SYSTEM INTERFACE ${CMAKE_BINARY_DIR}/generated/ros)
endfunction()
