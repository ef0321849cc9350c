#pragma once
// Diagnostics for bad input: every problem names its file and line
// ("path:line: message"). Readers collect them here instead of throwing or
// printing, so that a caller decides (warn and skip, or --strict: fail) and
// nothing already read is lost.
#include <cstdio>
#include <string>
#include <vector>

namespace objslam::io {

struct Diagnostic {
  enum class Level { kWarning, kError };
  Level level = Level::kError;
  std::string file;
  long line = 0;  ///< 1-based; 0 when the problem is the file as a whole
  std::string message;
  std::string str() const {
    std::string s = file;
    if (line > 0) s += ":" + std::to_string(line);
    s += level == Level::kError ? ": error: " : ": warning: ";
    return s + message;
  }
};

class Diagnostics {
 public:
  void error(const std::string& file, long line, const std::string& msg) {
    items_.push_back({Diagnostic::Level::kError, file, line, msg});
  }
  void warning(const std::string& file, long line, const std::string& msg) {
    items_.push_back({Diagnostic::Level::kWarning, file, line, msg});
  }
  const std::vector<Diagnostic>& items() const { return items_; }
  std::size_t errors() const {
    std::size_t n = 0;
    for (const auto& d : items_) n += d.level == Diagnostic::Level::kError;
    return n;
  }
  std::size_t warnings() const { return items_.size() - errors(); }
  bool ok(bool strict = false) const { return errors() == 0 && (!strict || warnings() == 0); }
  void print(std::FILE* f = stderr) const {
    for (const auto& d : items_) std::fprintf(f, "%s\n", d.str().c_str());
  }
  void clear() { items_.clear(); }

 private:
  std::vector<Diagnostic> items_;
};

/// The file a core parser reads, for its reports: core's parsers take a
/// report function and a context (PriorReportFn, core/frontend/priors.hpp)
/// instead of Diagnostics; report_error with a FileReport as the context
/// turns each report into an error of that file at its line.
struct FileReport {
  Diagnostics* diag;
  std::string file;
};
inline void report_error(void* ctx, long line, const char* message) {
  auto* r = static_cast<FileReport*>(ctx);
  r->diag->error(r->file, line, message);
}

}  // namespace objslam::io
