# platform: real backends. Never includes sim/; the file formats it shares
# with sim (TUM trajectories, map.csv, atomic writes, ATE) come from io/.
#  opencv/     VideoCapture camera, ONNX (cv::dnn) detector, RGB-D visual odometry
#  libcamera/  libcamera camera (only when libcamera-dev is found)
# The programs that use them (objslam-live, objslam-vo-eval) are in apps/.
# Backends need core types + geometry (not the solver/pipeline) and io's
# Diagnostics for the files they load (the detector's model and class names).
objslam_glob_library(objslam_platform_opencv ${CMAKE_CURRENT_SOURCE_DIR}/opencv
  DEPS objslam_hal objslam_geometry objslam_io ${OpenCV_LIBS} opencv_rgbd INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}/include)
if(LIBCAMERA_FOUND)
  objslam_glob_library(objslam_platform_libcamera ${CMAKE_CURRENT_SOURCE_DIR}/libcamera
    DEPS objslam_hal objslam_geometry PkgConfig::LIBCAMERA INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}/include)
endif()
