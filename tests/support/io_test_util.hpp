#pragma once
// Helpers for the io, sim_io and sim suites: temporary folders and diagnostic lookups.
#include <stdlib.h>
#include <unistd.h>

#include <cstdio>
#include <string>

#include "objslam/io/diag.hpp"
#include "test_support.hpp"

namespace objslam::test_io {

/// A fresh folder under /tmp, removed (recursively) on destruction.
struct TempDir {
  std::string path;
  TempDir() {
    char tmpl[] = "/tmp/objslam_io_XXXXXX";
    const char* p = ::mkdtemp(tmpl);
    path = p ? p : "";
  }
  ~TempDir() {
    if (!path.empty()) {
      const std::string cmd = "rm -rf '" + path + "'";
      if (std::system(cmd.c_str()) != 0) std::fprintf(stderr, "cannot remove %s\n", path.c_str());
    }
  }
  std::string file(const std::string& name) const { return path + "/" + name; }
  void write(const std::string& name, const std::string& text) const {
    std::FILE* f = std::fopen(file(name).c_str(), "wb");
    if (!f) return;
    std::fwrite(text.data(), 1, text.size(), f);
    std::fclose(f);
  }
  std::string read(const std::string& name) const { return objslam::test::slurp(file(name)); }
  void mkdir(const std::string& name) const {
    const std::string cmd = "mkdir -p '" + file(name) + "'";
    if (std::system(cmd.c_str()) != 0) std::fprintf(stderr, "mkdir failed\n");
  }
};

/// True when some diagnostic's "file:line: level: message" text starts with
/// `prefix` and contains `part`.
inline bool has_diag(const io::Diagnostics& d, const std::string& prefix, const std::string& part = "") {
  for (const auto& it : d.items()) {
    const std::string s = it.str();
    if (s.compare(0, prefix.size(), prefix) == 0 && s.find(part) != std::string::npos) return true;
  }
  return false;
}

inline std::string all_diags(const io::Diagnostics& d) {
  std::string s;
  for (const auto& it : d.items()) s += it.str() + "\n";
  return s;
}

}  // namespace objslam::test_io
