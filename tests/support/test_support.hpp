#pragma once
// Helpers shared by the suites: where the sources and ../shared are, and
// small file helpers - whole-file read and write, temporary paths and
// folders, the text of a tmpfile() stream, a command run with its output.
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cstdio>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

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

/// The whole file (binary); empty when it cannot be read.
inline std::string slurp(const std::string& path) {
  std::string s;
  if (std::FILE* f = std::fopen(path.c_str(), "rb")) {
    char b[4096];
    std::size_t n;
    while ((n = std::fread(b, 1, sizeof b, f)) > 0) s.append(b, n);
    std::fclose(f);
  }
  return s;
}

/// Writes `text` to `path` (binary, replacing it); the test fails when the
/// file cannot be created.
inline void write_file(const std::string& path, const std::string& text) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  REQUIRE(f != nullptr);
  std::fwrite(text.data(), 1, text.size(), f);
  std::fclose(f);
}

/// Everything written so far to a stream (a std::tmpfile() given to code
/// that prints), read from its start.
inline std::string read_all(std::FILE* f) {
  std::fflush(f);
  std::rewind(f);
  std::string s;
  char b[4096];
  std::size_t n;
  while ((n = std::fread(b, 1, sizeof b, f)) > 0) s.append(b, n);
  return s;
}

/// What a command function printed and returned.
struct CommandRun {
  int code = -1;
  std::string out, err;
};
/// Runs `command(argc, argv, out, err)` (a command of apps/commands, such as
/// objslam::apps::priors_command) on args, its two streams captured.
template <typename Command>
CommandRun run_captured(std::vector<std::string> args, Command command) {
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(&a[0]);
  std::FILE* o = std::tmpfile();
  std::FILE* e = std::tmpfile();
  REQUIRE(o != nullptr);
  REQUIRE(e != nullptr);
  CommandRun r;
  r.code = command(static_cast<int>(argv.size()), argv.data(), o, e);
  r.out = read_all(o);
  r.err = read_all(e);
  std::fclose(o);
  std::fclose(e);
  return r;
}

/// A path under /tmp unique within this run: /tmp/objslam_test_<pid>_<n>_<name>.
inline std::string tmp_path(const std::string& name) {
  static int n = 0;
  return "/tmp/objslam_test_" + std::to_string(::getpid()) + "_" + std::to_string(n++) + "_" + name;
}

/// A fresh folder /tmp/<prefix>_XXXXXX, removed when the test binary exits.
inline std::string make_temp_dir(const std::string& prefix) {
  struct Dirs {
    std::vector<std::string> dirs;
    ~Dirs() {
      std::error_code ec;
      for (const auto& d : dirs) std::filesystem::remove_all(d, ec);
    }
  };
  static Dirs made;
  std::string tmpl = "/tmp/" + prefix + "_XXXXXX";
  REQUIRE(::mkdtemp(&tmpl[0]) != nullptr);
  made.dirs.push_back(tmpl);
  return tmpl;
}

}  // namespace objslam::test

#define OBJSLAM_REQUIRE_SHARED()                                         \
  do {                                                                   \
    if (!::objslam::test::have_shared()) {                               \
      WARN("skipped: " << ::objslam::test::shared_dir() << " is absent"); \
      return;                                                            \
    }                                                                    \
  } while (0)
