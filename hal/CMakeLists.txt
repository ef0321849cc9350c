# hal: hardware-abstraction interfaces (plain structs + pure interfaces).
# Depends on core types only. hal/src holds backend-independent helpers
# (the stub "no device" backend, the fixed-size frame queue).
objslam_glob_library(objslam_hal ${CMAKE_CURRENT_SOURCE_DIR}/src CORE
  DEPS objslam_core_base INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}/include)
# The fault-injecting wrappers (hal/fault_injection.hpp): test and desktop
# code that sizes its frame copies on first use, so kept out of objslam_hal,
# whose objects tools/check_core.sh requires free of operator new.
objslam_glob_library(objslam_hal_faults ${CMAKE_CURRENT_SOURCE_DIR}/faults DEPS objslam_hal)
