# platform: real backends. Never includes sim/.
#  opencv/     VideoCapture camera, ONNX (cv::dnn) detector, RGB-D visual odometry, trajectory evaluation
#  libcamera/  libcamera camera (only when libcamera-dev is found)
#  live/       objslam-live, the on-robot program
#  tools/      objslam-vo-eval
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
  target_link_libraries(objslam-live PRIVATE objslam_platform_opencv objslam_core objslam_hal)
  if(TARGET objslam_platform_libcamera)
    target_link_libraries(objslam-live PRIVATE objslam_platform_libcamera)
    target_compile_definitions(objslam-live PRIVATE OBJSLAM_HAVE_LIBCAMERA=1)
  endif()
  if(EXISTS ${PROJECT_SOURCE_DIR}/core/include/objslam/core/pipeline/system.hpp)
    target_compile_definitions(objslam-live PRIVATE OBJSLAM_HAVE_SYSTEM=1)
  endif()
  objslam_project_flags(objslam-live)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tools/vo_eval.cpp)
  add_executable(objslam-vo-eval ${CMAKE_CURRENT_SOURCE_DIR}/tools/vo_eval.cpp)
  target_link_libraries(objslam-vo-eval PRIVATE objslam_platform_opencv)
  objslam_project_flags(objslam-vo-eval)
endif()
