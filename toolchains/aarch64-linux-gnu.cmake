# Cross toolchain for Debian's aarch64 cross compilers (crossbuild-essential-arm64).
# CTest runs the cross-built suites through qemu-user with the target sysroot.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(OBJSLAM_TRIPLE aarch64-linux-gnu)
set(CMAKE_C_COMPILER ${OBJSLAM_TRIPLE}-gcc)
set(CMAKE_CXX_COMPILER ${OBJSLAM_TRIPLE}-g++)
set(CMAKE_FIND_ROOT_PATH /usr/${OBJSLAM_TRIPLE} /usr/lib/${OBJSLAM_TRIPLE})
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
# Eigen and Catch2 are architecture-independent headers under /usr/include and
# /usr/share: let find_package see the host's copies.
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64;-L;/usr/${OBJSLAM_TRIPLE})
set(OBJSLAM_CORE_ONLY ON CACHE BOOL "" FORCE)
