# sim: dataset replay backend, readers/importers, synthetic generator,
# LLM priors tools, the paper bench and the solver benchmarks' scene (the
# metrics and plots are eval/). The file formats shared with platform/ (TUM, detections.csv, map.csv,
# atomic writes, ATE) are in io/; the programs (objslam, the benchmark
# programs) and their option parsing in apps/.
#  sim/io      (no OpenCV: the dataset folder, replay backends, importers of
#              other systems' detections, JSON, PGM, objects.csv, camera) - also cross-built
#  sim/...     OpenCV-dependent parts only in the native build
objslam_glob_library(objslam_sim_io ${CMAKE_CURRENT_SOURCE_DIR}/io
  DEPS objslam_io objslam_core objslam_hal INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}/include)
# sim/runner: dataset -> System -> outputs, OpenCV-free (the golden suite runs
# it on aarch64 under qemu); image decoders beyond PGM are injected by callers.
objslam_glob_library(objslam_sim_runner ${CMAKE_CURRENT_SOURCE_DIR}/runner
  DEPS objslam_sim_io objslam_core)
if(NOT OBJSLAM_CORE_ONLY)
  foreach(part imageio synth llm bench)
    objslam_glob_library(objslam_sim_${part} ${CMAKE_CURRENT_SOURCE_DIR}/${part}
      DEPS objslam_sim_runner objslam_sim_io opencv_core opencv_imgproc opencv_imgcodecs)
  endforeach()
  # The paper bench runs and evaluates: the one part of sim/ that uses eval/.
  target_link_libraries(objslam_sim_bench PUBLIC objslam_eval)
  if(CURL_FOUND AND TARGET objslam_sim_llm)
    target_link_libraries(objslam_sim_llm PUBLIC CURL::libcurl)
  endif()
  if(TARGET nlohmann_json::nlohmann_json AND TARGET objslam_sim_llm)
    target_link_libraries(objslam_sim_llm PUBLIC nlohmann_json::nlohmann_json)
  endif()
endif()
# sim/rosbag: TUM RGB-D bags read into a Dataset and written from a folder
# (objslam/sim/rosbag.hpp), with Debian's ROS 1 packages (cmake/ObjslamRos.cmake):
# only in the native build, and only when they are installed.
if(OBJSLAM_HAVE_ROSBAG)
  objslam_glob_library(objslam_sim_rosbag ${CMAKE_CURRENT_SOURCE_DIR}/rosbag
    DEPS objslam_sim_runner objslam_sim_io objslam_ros1_bag)
endif()
# The solver benchmarks' synthetic scene and counting allocation hook
# (header-only, Eigen + core): shared by the benchmark programs (apps/bench)
# and the core suites (tests/core), and cross-built with them.
add_library(objslam_solverbench_support INTERFACE)
target_include_directories(objslam_solverbench_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/solverbench/include)
target_link_libraries(objslam_solverbench_support INTERFACE objslam_core)

# libFuzzer targets for the text/JSON/PGM parsers (sim/fuzz/fuzz_*.cpp), with
# clang: tools/fuzz.sh configures -DOBJSLAM_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++-14.
# The io/src and sim/io sources are compiled into each target with coverage
# instrumentation (fuzzer-no-link) + ASan/UBSan; nothing else is rebuilt.
if(OBJSLAM_FUZZ)
  file(GLOB _fuzz_io_srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/io/src/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/io/*.cpp)
  set(_fuzz_san -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
  add_library(objslam_sim_io_fuzz OBJECT ${_fuzz_io_srcs})
  target_include_directories(objslam_sim_io_fuzz PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
    ${PROJECT_SOURCE_DIR}/io/include ${PROJECT_SOURCE_DIR}/core/include ${PROJECT_SOURCE_DIR}/hal/include)
  target_link_libraries(objslam_sim_io_fuzz PUBLIC Eigen3::Eigen)
  target_compile_options(objslam_sim_io_fuzz PRIVATE -fsanitize=fuzzer-no-link,address,undefined
    -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
  objslam_project_flags(objslam_sim_io_fuzz)
  file(GLOB _fuzz_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_*.cpp)
  foreach(_f ${_fuzz_srcs})
    get_filename_component(_n ${_f} NAME_WE)
    add_executable(${_n} ${_f})
    target_link_libraries(${_n} PRIVATE objslam_sim_io_fuzz)
    target_compile_options(${_n} PRIVATE ${_fuzz_san})
    target_link_options(${_n} PRIVATE ${_fuzz_san})
    objslam_project_flags(${_n})
  endforeach()
endif()
