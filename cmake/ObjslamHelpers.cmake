# Shared compile flags and small helpers.
#
# Flags (why):
#  -Wall -Wextra -Werror -Wshadow -Wdouble-promotion: project code only;
#  -ffp-contract=off: no fused multiply-add contraction, so x86-64 and aarch64
#   round alike and golden files match across architectures;
#  never -march=native / -ffast-math (crashes and non-reproducible results
#   reported against our peers).
set(OBJSLAM_WARNINGS -Wall -Wextra -Werror -Wshadow -Wdouble-promotion)
set(OBJSLAM_FP_FLAGS -ffp-contract=off)

if(OBJSLAM_SANITIZE)
  # -fno-sanitize=vptr: the vptr check needs RTTI, which core and hal are built without.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize=vptr -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  # The tests' counting operator new/delete replacements (malloc/free inside)
  # trip GCC 12's -Wmismatched-new-delete once the sanitizers' inlining shows
  # both sides; the pairing is correct by construction.
  add_compile_options(-Wno-mismatched-new-delete)
endif()

function(objslam_project_flags target)
  get_target_property(_type ${target} TYPE)
  if(_type STREQUAL "INTERFACE_LIBRARY")
    return()
  endif()
  target_compile_options(${target} PRIVATE ${OBJSLAM_WARNINGS} ${OBJSLAM_FP_FLAGS})
endfunction()

# Core code: no exceptions, no RTTI (it must build for a bare firmware target).
function(objslam_core_flags target)
  objslam_project_flags(${target})
  get_target_property(_type ${target} TYPE)
  if(NOT _type STREQUAL "INTERFACE_LIBRARY")
    target_compile_options(${target} PRIVATE -fno-exceptions -fno-rtti)
  endif()
endfunction()

# objslam_glob_library(NAME DIR [CORE] DEPS ...)
# One static library from every .cpp in DIR (non-recursive), so that parallel
# work adds files without editing CMake. An empty DIR gives an INTERFACE target.
function(objslam_glob_library name dir)
  cmake_parse_arguments(ARG "CORE" "" "DEPS;INCLUDES" ${ARGN})
  file(GLOB _srcs CONFIGURE_DEPENDS ${dir}/*.cpp)
  if(_srcs)
    add_library(${name} STATIC ${_srcs})
    target_link_libraries(${name} PUBLIC ${ARG_DEPS})
    if(ARG_INCLUDES)
      target_include_directories(${name} PUBLIC ${ARG_INCLUDES})
    endif()
    if(ARG_CORE)
      objslam_core_flags(${name})
    else()
      objslam_project_flags(${name})
    endif()
  else()
    add_library(${name} INTERFACE)
    target_link_libraries(${name} INTERFACE ${ARG_DEPS})
    if(ARG_INCLUDES)
      target_include_directories(${name} INTERFACE ${ARG_INCLUDES})
    endif()
  endif()
endfunction()

# objslam_add_tests(DIR PREFIX LIBS ...)
# One Catch2 executable per tests DIR/test_*.cpp, registered with CTest. Under
# a cross toolchain CTest runs them through CMAKE_CROSSCOMPILING_EMULATOR (qemu).
# Tests run with the project's root as working directory; OBJSLAM_SOURCE_DIR and
# OBJSLAM_SHARED_DIR (../shared, may be absent) are compiled in.
function(objslam_add_tests dir prefix)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  file(GLOB _tests CONFIGURE_DEPENDS ${dir}/test_*.cpp)
  foreach(_t ${_tests})
    get_filename_component(_n ${_t} NAME_WE)
    set(_exe ${prefix}_${_n})
    add_executable(${_exe} ${_t})
    target_link_libraries(${_exe} PRIVATE objslam_catch_main ${ARG_LIBS})
    objslam_project_flags(${_exe})
    add_test(NAME ${_exe} COMMAND ${_exe} --use-colour no WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(${_exe} PROPERTIES LABELS ${prefix} TIMEOUT 900)
    # `cmake --build B --target objslam_tests` builds the suites and what they
    # link, not the apps and benchmarks (the sanitizer build of tools/test.sh).
    if(NOT TARGET objslam_tests)
      add_custom_target(objslam_tests)
    endif()
    add_dependencies(objslam_tests ${_exe})
  endforeach()
endfunction()
