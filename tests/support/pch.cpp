// The owner of the suites' precompiled header (objslam_test_pch in
// cmake/ObjslamHelpers.cmake): CMake compiles Catch2 and Eigen into its PCH
// once a build, and every suite reuses it. Nothing else is compiled here.
