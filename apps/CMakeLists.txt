# apps: the programs, their mains and their option parsing, on one parser.
#  cli/       objslam_cli: the command-line parser of every program and command
#             (C++ standard library only)
#  commands/  objslam_commands: the commands the suites drive directly - the
#             options of `objslam run`, `objslam import` (OpenCV-free, also
#             cross-built) and, in the native build, `objslam priors`
#  objslam/   the `objslam` program: main.cpp dispatches, one cmd_<name>.cpp a command
#  checkpoint/ objslam_checkpoint: the journal of the core's inputs and its manifest,
#             what objslam-live --resume and objslam_ros ~resume continue from
#  live/      objslam-live, the on-robot program (platform's backends + core + io's writers)
#  vo_eval/   objslam-vo-eval (platform's visual odometry, io's TUM readers and ATE)
#  bench/     objslam-bench-solver (the online solver, and Ceres on the same window
#             problems when built with it) and objslam-bench-system (the whole
#             per-frame core path), on sim/solverbench's synthetic scene
add_library(objslam_cli STATIC ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli.cpp)
target_include_directories(objslam_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cli/include)
objslam_project_flags(objslam_cli)

set(_command_srcs ${CMAKE_CURRENT_SOURCE_DIR}/commands/run_options.cpp ${CMAKE_CURRENT_SOURCE_DIR}/commands/import_command.cpp)
if(NOT OBJSLAM_CORE_ONLY)
  list(APPEND _command_srcs ${CMAKE_CURRENT_SOURCE_DIR}/commands/priors_command.cpp)
endif()
add_library(objslam_commands STATIC ${_command_srcs})
target_include_directories(objslam_commands PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/commands/include)
target_link_libraries(objslam_commands PUBLIC objslam_cli objslam_sim_runner objslam_sim_io)
if(NOT OBJSLAM_CORE_ONLY)
  target_link_libraries(objslam_commands PUBLIC objslam_sim_llm)
endif()
objslam_project_flags(objslam_commands)
objslam_use_lib_pch(objslam_commands desktop)

if(OBJSLAM_CORE_ONLY)
  return()
endif()

add_library(objslam_checkpoint STATIC ${CMAKE_CURRENT_SOURCE_DIR}/checkpoint/checkpoint.cpp)
target_include_directories(objslam_checkpoint PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/checkpoint/include)
target_link_libraries(objslam_checkpoint PUBLIC objslam_io objslam_core)
objslam_project_flags(objslam_checkpoint)

file(GLOB _objslam_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/objslam/*.cpp)
add_executable(objslam ${_objslam_srcs})
target_link_libraries(objslam PRIVATE objslam_commands objslam_sim_bench objslam_eval objslam_sim_synth objslam_sim_llm
  objslam_sim_imageio objslam_sim_io objslam_platform_opencv)
objslam_project_flags(objslam)
if(TARGET objslam_sim_rosbag)
  target_link_libraries(objslam PRIVATE objslam_sim_rosbag)
  target_compile_definitions(objslam PRIVATE OBJSLAM_HAVE_ROSBAG=1)
endif()

file(GLOB _live_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/live/*.cpp)
add_executable(objslam-live ${_live_srcs})
# objslam_sim_imageio/_io: --camera dataset:DIR (a recorded sequence with depth as the camera).
target_link_libraries(objslam-live PRIVATE objslam_cli objslam_checkpoint objslam_hal_faults objslam_platform_opencv objslam_sim_imageio objslam_sim_io
  objslam_io objslam_core objslam_hal)
if(TARGET objslam_platform_libcamera)
  target_link_libraries(objslam-live PRIVATE objslam_platform_libcamera)
  target_compile_definitions(objslam-live PRIVATE OBJSLAM_HAVE_LIBCAMERA=1)
endif()
objslam_project_flags(objslam-live)

add_executable(objslam-vo-eval ${CMAKE_CURRENT_SOURCE_DIR}/vo_eval/vo_eval.cpp)
target_link_libraries(objslam-vo-eval PRIVATE objslam_cli objslam_platform_opencv objslam_io)
objslam_project_flags(objslam-vo-eval)

# Benchmark programs, not tests: they print numbers (docs/SOLVER.md).
foreach(_b solver system)
  add_executable(objslam-bench-${_b} ${CMAKE_CURRENT_SOURCE_DIR}/bench/${_b}_bench.cpp)
  target_link_libraries(objslam-bench-${_b} PRIVATE objslam_cli objslam_solverbench_support objslam_core)
  objslam_project_flags(objslam-bench-${_b})
endforeach()
if(Ceres_FOUND)
  target_link_libraries(objslam-bench-solver PRIVATE Ceres::ceres)
  target_compile_definitions(objslam-bench-solver PRIVATE OBJSLAM_HAVE_CERES=1)
endif()

# The ROS 1 node (native desktop only; cmake/ObjslamRos.cmake).
if(OBJSLAM_HAVE_ROSNODE)
  add_subdirectory(ros)
endif()
