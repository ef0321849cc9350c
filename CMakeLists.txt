cmake_minimum_required(VERSION 3.22)
project(objslam VERSION 0.1.0 LANGUAGES C CXX)

# ---------------------------------------------------------------------------
# Options
# ---------------------------------------------------------------------------
# OBJSLAM_CORE_ONLY: build only what needs Eigen + the C++ standard library
# (core, hal, io, the OpenCV-free parts of sim and their tests). This is what the
# cross builds for aarch64/armhf use; a firmware image never links OpenCV.
option(OBJSLAM_CORE_ONLY "Build only core, hal and OpenCV-free code" OFF)
option(OBJSLAM_BUILD_TESTS "Build the Catch2 suites" ON)
option(OBJSLAM_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(OBJSLAM_FUZZ "Build libFuzzer targets (needs clang)" OFF)
# Capacity profile: "desktop" (default) or "firmware" (small). See
# core/include/objslam/core/capacity.hpp for what each profile sets.
set(OBJSLAM_PROFILE "desktop" CACHE STRING "Capacity profile: desktop | firmware")
set_property(CACHE OBJSLAM_PROFILE PROPERTY STRINGS desktop firmware)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

find_program(CCACHE_PROGRAM ccache)
# A launcher given on the command line (e.g. a timing wrapper) wins.
if(CCACHE_PROGRAM AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

include(cmake/ObjslamHelpers.cmake)
# 64-bit file offsets and inode numbers on 32-bit targets (armhf): without it
# stat()/readdir() fail with EOVERFLOW on large file systems (and under qemu
# on a 64-bit host).
add_compile_definitions(_FILE_OFFSET_BITS=64)

# ---------------------------------------------------------------------------
# Dependencies: Debian 12 packages only (tools/setup.sh installs them).
# ---------------------------------------------------------------------------
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
if(NOT OBJSLAM_CORE_ONLY)
  find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs calib3d features2d videoio dnn)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(LIBCAMERA IMPORTED_TARGET libcamera)
  find_package(CURL)
  find_package(nlohmann_json 3 QUIET)
  find_package(Ceres 2.1 QUIET)
endif()
include(cmake/ObjslamRos.cmake)

add_subdirectory(core)
add_subdirectory(hal)
add_subdirectory(io)
add_subdirectory(sim)
if(NOT OBJSLAM_CORE_ONLY)
  add_subdirectory(eval)
  add_subdirectory(platform)
endif()
add_subdirectory(apps)
if(OBJSLAM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
