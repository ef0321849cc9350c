# hal: hardware-abstraction interfaces (plain structs + pure interfaces).
# Depends on core types only. hal/src holds backend-independent helpers
# (the stub "no device" backend, the fixed-size frame queue).
objslam_glob_library(objslam_hal ${CMAKE_CURRENT_SOURCE_DIR}/src CORE
  DEPS objslam_core_base INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}/include)
