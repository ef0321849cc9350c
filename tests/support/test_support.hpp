#pragma once
// Helpers shared by the suites.
#include <string>
#include <sys/stat.h>

namespace objslam::test {

inline std::string source_dir() { return OBJSLAM_SOURCE_DIR; }
inline std::string shared_dir() { return OBJSLAM_SHARED_DIR; }

inline bool path_exists(const std::string& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0;
}

// ../shared is beside the project in CI but absent in a user's clone: suites
// that use it call this and skip cleanly (Catch2 v2 has no SKIP, so the test
// case passes with a warning naming the missing folder).
inline bool have_shared() { return path_exists(shared_dir() + "/data"); }

}  // namespace objslam::test

#define OBJSLAM_REQUIRE_SHARED()                                         \
  do {                                                                   \
    if (!::objslam::test::have_shared()) {                               \
      WARN("skipped: " << ::objslam::test::shared_dir() << " is absent"); \
      return;                                                            \
    }                                                                    \
  } while (0)
