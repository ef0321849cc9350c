# core: Eigen 3.4 + the C++17 standard library only. No OpenCV, libcamera,
# iostream/fstream, exceptions or RTTI; no heap after initialisation.
# Sub-libraries (one-way: base <- geometry <- {solver, frontend} <- pipeline):
add_library(objslam_core_base INTERFACE)
target_include_directories(objslam_core_base INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(objslam_core_base INTERFACE Eigen3::Eigen)
# Fixed-size Eigen objects are only ever held by value in std::array/fixed
# members; EIGEN_MAX_STATIC_ALIGN_BYTES stays default. Capacity profile:
if(OBJSLAM_PROFILE STREQUAL "firmware")
  target_compile_definitions(objslam_core_base INTERFACE OBJSLAM_PROFILE_FIRMWARE=1)
endif()

objslam_glob_library(objslam_geometry ${CMAKE_CURRENT_SOURCE_DIR}/src/geometry CORE DEPS objslam_core_base)
objslam_glob_library(objslam_solver   ${CMAKE_CURRENT_SOURCE_DIR}/src/solver   CORE DEPS objslam_geometry)
objslam_glob_library(objslam_frontend ${CMAKE_CURRENT_SOURCE_DIR}/src/frontend CORE DEPS objslam_geometry)
objslam_glob_library(objslam_pipeline ${CMAKE_CURRENT_SOURCE_DIR}/src/pipeline CORE DEPS objslam_solver objslam_frontend)

# Umbrella target: everything in core.
add_library(objslam_core INTERFACE)
target_link_libraries(objslam_core INTERFACE objslam_pipeline objslam_solver objslam_frontend objslam_geometry)
