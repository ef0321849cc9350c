# Shared compile flags and small helpers.
#
# Flags (why):
#  -Wall -Wextra -Werror -Wshadow -Wdouble-promotion: project code only;
#  -ffp-contract=off: no fused multiply-add contraction, so x86-64 and aarch64
#   round alike and golden files match across architectures;
#  never -march=native / -ffast-math (crashes and non-reproducible results
#   reported against our peers).
option(OBJSLAM_PCH "Precompiled headers (Eigen, Catch2) for the libraries and the suites" ON)
set(OBJSLAM_LIB_PCH_HEADERS <Eigen/Dense> <algorithm> <array> <cmath> <cstdint> <cstdio> <memory> <string> <vector>)
set(OBJSLAM_TEST_PCH_HEADERS <catch2/catch.hpp> ${OBJSLAM_LIB_PCH_HEADERS})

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
      objslam_use_lib_pch(${name} core)
    else()
      objslam_project_flags(${name})
      objslam_use_lib_pch(${name} desktop)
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
    objslam_use_test_pch(${_exe} ${_t})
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

# Precompiled headers of the libraries (CI time, issue 15): Eigen and the
# common standard headers, parsed once a build for each set of flags. The
# first core library (-fno-exceptions -fno-rtti) owns the "core" PCH and the
# other core libraries reuse it; the first desktop library (io) owns the
# "desktop" one for io, sim and platform. Only third-party and standard
# headers go in: a library still includes what it uses.
function(objslam_use_lib_pch name kind)
  if(NOT OBJSLAM_PCH)
    return()
  endif()
  get_property(_owner GLOBAL PROPERTY OBJSLAM_PCH_OWNER_${kind})
  if(_owner)
    target_precompile_headers(${name} REUSE_FROM ${_owner})
  else()
    target_precompile_headers(${name} PRIVATE ${OBJSLAM_LIB_PCH_HEADERS})
    set_property(GLOBAL PROPERTY OBJSLAM_PCH_OWNER_${kind} ${name})
  endif()
endfunction()

# Precompiled headers of the suites (CI time, issue 15): Catch2 and Eigen are
# parsed once per build, into objslam_test_pch's PCH, and every suite reuses
# it (same compiler flags, so GCC accepts it; -Winvalid-pch with -Werror fails
# the build if it ever would not). A suite that configures Eigen before its
# first include (a `#define EIGEN_...` such as EIGEN_RUNTIME_NO_MALLOC) must
# see Eigen's headers itself, so it is compiled without the PCH.
# OBJSLAM_PCH=OFF turns precompiled headers off (e.g. to time a build).
function(objslam_use_test_pch exe src)
  if(NOT OBJSLAM_PCH)
    return()
  endif()
  if(NOT TARGET objslam_test_pch)
    add_library(objslam_test_pch OBJECT ${PROJECT_SOURCE_DIR}/tests/support/pch.cpp)
    target_link_libraries(objslam_test_pch PRIVATE objslam_catch_main objslam_core_base)
    objslam_project_flags(objslam_test_pch)
    target_precompile_headers(objslam_test_pch PRIVATE ${OBJSLAM_TEST_PCH_HEADERS})
  endif()
  file(STRINGS ${src} _eigen_config REGEX "^#define EIGEN_")
  if(NOT _eigen_config)
    target_precompile_headers(${exe} REUSE_FROM objslam_test_pch)
  endif()
endfunction()
