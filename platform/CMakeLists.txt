# platform: real backends. Never includes sim/; the file formats it shares
# with sim (TUM trajectories, map.csv, atomic writes, ATE) come from io/.
#  opencv/     VideoCapture camera, ONNX (cv::dnn) detector, RGB-D visual odometry
#  libcamera/  libcamera camera (only when libcamera-dev is found)
#  live/       objslam-live, the on-robot program (core pipeline + io writers)
#  tools/      objslam-vo-eval (io's TUM readers and ATE)
# Backends need only core types + geometry (not the solver/pipeline).
objslam_glob_library(objslam_platform_opencv ${CMAKE_CURRENT_SOURCE_DIR}/opencv
  DEPS objslam_hal objslam_geometry ${OpenCV_LIBS} opencv_rgbd INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}/include)
if(LIBCAMERA_FOUND)
  objslam_glob_library(objslam_platform_libcamera ${CMAKE_CURRENT_SOURCE_DIR}/libcamera
    DEPS objslam_hal objslam_geometry PkgConfig::LIBCAMERA INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}/include)
endif()
file(GLOB _live_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/live/*.cpp)
if(_live_srcs)
  add_executable(objslam-live ${_live_srcs})
  target_link_libraries(objslam-live PRIVATE objslam_platform_opencv objslam_io objslam_core objslam_hal)
  if(TARGET objslam_platform_libcamera)
    target_link_libraries(objslam-live PRIVATE objslam_platform_libcamera)
    target_compile_definitions(objslam-live PRIVATE OBJSLAM_HAVE_LIBCAMERA=1)
  endif()
  objslam_project_flags(objslam-live)
endif()
add_executable(objslam-vo-eval ${CMAKE_CURRENT_SOURCE_DIR}/tools/vo_eval.cpp)
target_link_libraries(objslam-vo-eval PRIVATE objslam_platform_opencv objslam_io)
objslam_project_flags(objslam-vo-eval)
