# core: Eigen 3.4 + the C++17 standard library only. No OpenCV, libcamera,
# iostream/fstream, exceptions or RTTI; no heap after initialisation.
# Sub-libraries (one-way: base <- geometry <- factors <- {solver, frontend} <- pipeline):
add_library(objslam_core_base INTERFACE)
target_include_directories(objslam_core_base INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(objslam_core_base INTERFACE Eigen3::Eigen)
# Fixed-size Eigen objects are only ever held by value in std::array/fixed
# members; EIGEN_MAX_STATIC_ALIGN_BYTES stays default. Capacity profile:
if(OBJSLAM_PROFILE STREQUAL "firmware")
  target_compile_definitions(objslam_core_base INTERFACE OBJSLAM_PROFILE_FIRMWARE=1)
endif()

objslam_glob_library(objslam_geometry ${CMAKE_CURRENT_SOURCE_DIR}/src/geometry CORE DEPS objslam_core_base)
# The five factors of the paper (Eqs. 1-3): headers in include/.../factors/.
objslam_glob_library(objslam_factors  ${CMAKE_CURRENT_SOURCE_DIR}/src/factors  CORE DEPS objslam_geometry)
objslam_glob_library(objslam_solver   ${CMAKE_CURRENT_SOURCE_DIR}/src/solver   CORE DEPS objslam_factors)
objslam_glob_library(objslam_frontend ${CMAKE_CURRENT_SOURCE_DIR}/src/frontend CORE DEPS objslam_factors)
# Generated tables (tools/make_embeddings.py; inputs: core/data/*.csv and the
# GloVe vectors named in that script), kept apart from hand-written code.
target_sources(objslam_frontend PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/generated/embeddings_data.cpp
                                        ${CMAKE_CURRENT_SOURCE_DIR}/generated/priors_data.cpp)
objslam_glob_library(objslam_pipeline ${CMAKE_CURRENT_SOURCE_DIR}/src/pipeline CORE DEPS objslam_solver objslam_frontend)

# Umbrella target: everything in core.
add_library(objslam_core INTERFACE)
target_link_libraries(objslam_core INTERFACE objslam_pipeline objslam_solver objslam_frontend objslam_factors objslam_geometry)
