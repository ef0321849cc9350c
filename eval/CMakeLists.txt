# eval: the metrics of a run against a dataset's ground truth (TP/FP/FN, 3-D
# IoU, centroid and size errors, ATE through io/, IoU over time; docs/EVAL.md)
# and the report figures (OpenCV drawing). Includes core, io, sim/io (the
# dataset folder's objects.csv reader) and OpenCV; nothing of sim/ beyond
# sim/io, of platform/ or of apps/. Used by `objslam eval` and `objslam demo`
# (apps/) and by the paper bench (sim/bench). Native build only (OpenCV).
objslam_glob_library(objslam_eval ${CMAKE_CURRENT_SOURCE_DIR}/src
  DEPS objslam_sim_io objslam_io objslam_core opencv_core opencv_imgproc opencv_imgcodecs
  INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}/include)
