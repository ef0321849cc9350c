# platform: real backends. Never includes sim/.
objslam_glob_library(objslam_platform_opencv ${CMAKE_CURRENT_SOURCE_DIR}/opencv
  DEPS objslam_hal objslam_core ${OpenCV_LIBS} INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}/include)
if(LIBCAMERA_FOUND)
  objslam_glob_library(objslam_platform_libcamera ${CMAKE_CURRENT_SOURCE_DIR}/libcamera
    DEPS objslam_hal objslam_core PkgConfig::LIBCAMERA INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}/include)
endif()
file(GLOB _live_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/live/*.cpp)
if(_live_srcs)
  add_executable(objslam-live ${_live_srcs})
  target_link_libraries(objslam-live PRIVATE objslam_platform_opencv objslam_core objslam_hal)
  if(TARGET objslam_platform_libcamera)
    target_link_libraries(objslam-live PRIVATE objslam_platform_libcamera)
    target_compile_definitions(objslam-live PRIVATE OBJSLAM_HAVE_LIBCAMERA=1)
  endif()
  objslam_project_flags(objslam-live)
endif()
