find_package(Catch2 2 REQUIRED)
add_library(objslam_catch_main STATIC catch_main.cpp)
target_link_libraries(objslam_catch_main PUBLIC Catch2::Catch2)
target_compile_definitions(objslam_catch_main PUBLIC
  OBJSLAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  OBJSLAM_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
target_include_directories(objslam_catch_main PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
# Catch2's own implementation (the test runner, not code under test) at -O1,
# and without the sanitizers' instrumentation in the sanitizer build, where it
# was the second-longest compilation (85 s; issue 15, CI time). Memory the
# runner allocates still goes through ASan's malloc, and every suite's own
# code stays instrumented.
target_compile_options(objslam_catch_main PRIVATE -O1)
if(OBJSLAM_SANITIZE)
  target_compile_options(objslam_catch_main PRIVATE -fno-sanitize=all)
endif()

# Label "core"/"hal"/"io"/"sim_io"/"golden" suites also run cross-built under qemu.
objslam_add_tests(${CMAKE_CURRENT_SOURCE_DIR}/core core LIBS objslam_core objslam_solverbench_support)
objslam_add_tests(${CMAKE_CURRENT_SOURCE_DIR}/hal hal LIBS objslam_hal_faults objslam_hal objslam_core)
objslam_add_tests(${CMAKE_CURRENT_SOURCE_DIR}/io io LIBS objslam_io)
objslam_add_tests(${CMAKE_CURRENT_SOURCE_DIR}/sim_io sim_io LIBS objslam_commands objslam_sim_io)
objslam_add_tests(${CMAKE_CURRENT_SOURCE_DIR}/golden golden LIBS objslam_commands objslam_sim_runner objslam_sim_io)
if(NOT OBJSLAM_CORE_ONLY)
  objslam_add_tests(${CMAKE_CURRENT_SOURCE_DIR}/sim sim LIBS objslam_commands objslam_sim_bench objslam_eval objslam_sim_synth objslam_sim_llm objslam_sim_imageio objslam_sim_io objslam_platform_opencv)
  objslam_add_tests(${CMAKE_CURRENT_SOURCE_DIR}/eval eval LIBS objslam_eval)
  objslam_add_tests(${CMAKE_CURRENT_SOURCE_DIR}/platform platform LIBS objslam_platform_opencv objslam_io objslam_hal objslam_core)
  # tests/apps run the built programs (paths compiled in). Not in the
  # sanitizer build, which builds only the suites and what they link.
  if(NOT OBJSLAM_SANITIZE AND TARGET objslam AND TARGET objslam-live)
    objslam_add_tests(${CMAKE_CURRENT_SOURCE_DIR}/apps apps LIBS objslam_checkpoint objslam_io opencv_core opencv_videoio)
    foreach(_t apps_test_live_eval apps_test_live_faults)
      target_compile_definitions(${_t} PRIVATE OBJSLAM_EXE="$<TARGET_FILE:objslam>"
        OBJSLAM_LIVE_EXE="$<TARGET_FILE:objslam-live>")
      add_dependencies(${_t} objslam objslam-live)
    endforeach()
  endif()
  # The bag reader and writer (native only: cmake/ObjslamRos.cmake).
  if(TARGET objslam_sim_rosbag)
    objslam_add_tests(${CMAKE_CURRENT_SOURCE_DIR}/rosbag rosbag LIBS objslam_sim_rosbag objslam_sim_synth objslam_sim_imageio objslam_sim_runner objslam_sim_io)
    target_compile_definitions(rosbag_test_bag_cli PRIVATE OBJSLAM_EXE="$<TARGET_FILE:objslam>")
    add_dependencies(rosbag_test_bag_cli objslam)
  endif()
  # The ROS node (apps/ros): the suites run a ROS master of their own and
  # rosbag's player, so they are registered only when those are installed
  # (ros-core, python3-rosbag: tools/setup.sh); without them, or without the
  # node, there is no ros suite.
  if(TARGET objslam_ros)
    find_program(OBJSLAM_ROSMASTER rosmaster PATHS /usr/bin NO_DEFAULT_PATH)
    find_program(OBJSLAM_ROSBAG_PLAY play PATHS /usr/lib/rosbag NO_DEFAULT_PATH)
    if(OBJSLAM_ROSMASTER AND OBJSLAM_ROSBAG_PLAY)
      objslam_add_tests(${CMAKE_CURRENT_SOURCE_DIR}/ros ros LIBS objslam_ros_node_lib objslam_io)
      foreach(_t ros_test_node ros_test_node_faults ros_test_node_resume)
        if(TARGET ${_t})
          target_compile_definitions(${_t} PRIVATE OBJSLAM_EXE="$<TARGET_FILE:objslam>"
            OBJSLAM_ROS_EXE="$<TARGET_FILE:objslam_ros>" OBJSLAM_ROS_BAGDET_EXE="$<TARGET_FILE:objslam_ros_bag_detections>"
            ROSMASTER_EXE="${OBJSLAM_ROSMASTER}" ROSBAG_PLAY_EXE="${OBJSLAM_ROSBAG_PLAY}")
          add_dependencies(${_t} objslam objslam_ros objslam_ros_bag_detections)
          # One master each, on ports of their own: they may run side by side.
          set_tests_properties(${_t} PROPERTIES TIMEOUT 300)
        endif()
      endforeach()
      message(STATUS "ROS node suites: yes (tests/ros)")
    else()
      message(STATUS "ROS node suites: no (install ros-core python3-rosbag: tools/setup.sh)")
    endif()
  endif()
  if(TARGET objslam_platform_libcamera)
    objslam_add_tests(${CMAKE_CURRENT_SOURCE_DIR}/libcamera libcamera LIBS objslam_platform_libcamera objslam_hal objslam_core)
  endif()
endif()

# ctest -j starts the costliest suites first: a new build folder has no timing
# history (Testing/Temporary/CTestCostData.txt), and the longest suite, started
# last in name order, would run alone at the end. Seconds under ASan+UBSan
# (apps_test_live_faults, native only: ~10 s, most of it starting programs).
foreach(_cost IN ITEMS sim_test_bench_paper:130 apps_test_live_faults:10 core_test_system:39 platform_test_vo_tum:23 sim_test_real_fr2_frontend:22
                       core_test_solver:16 sim_io_test_importers:10 sim_io_test_import_cli:8 golden_test_golden:3
                       ros_test_node_faults:10 ros_test_node_resume:10 ros_test_node:6)
  string(REPLACE ":" ";" _cost ${_cost})
  list(GET _cost 0 _name)
  list(GET _cost 1 _seconds)
  if(TEST ${_name})
    set_tests_properties(${_name} PROPERTIES COST ${_seconds})
  endif()
endforeach()

# Short functions (issue 15): no C++ function of the project's sources over 100
# lines (tools/long_functions.sh lists them; exit 1 when some are). A source
# check, so once, in the native build.
if(NOT CMAKE_CROSSCOMPILING AND NOT OBJSLAM_SANITIZE)
  add_test(NAME style_test_function_length COMMAND bash ${PROJECT_SOURCE_DIR}/tools/long_functions.sh -n 100)
  set_tests_properties(style_test_function_length PROPERTIES LABELS "style;nosan")
endif()
