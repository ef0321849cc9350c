# io: the desktop support library below both platform/ and sim/ (OpenCV-free,
# also cross-built for aarch64/armhf). One reader and one writer per file
# format that more than one program uses: text/CSV helpers and Diagnostics
# (file:line errors), atomic file writes with fsync, TUM trajectories and
# lists, detections.csv, the run outputs (map.csv, trajectory.txt, timing.csv,
# map.ply, summary.json) and their readers, ATE with Horn alignment.
# Depends on core (types, geometry; System for the rows of a running map).
objslam_glob_library(objslam_io ${CMAKE_CURRENT_SOURCE_DIR}/src
  DEPS objslam_core INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}/include)
