#pragma once
// The problems a core parser reports through a report function (core's
// PriorReportFn: ctx, 1-based line, message), collected for the suites that
// check them (tests/core/test_priors.cpp, tests/sim/test_priors_check.cpp).
#include <string>
#include <vector>

namespace objslam::test {

struct Problem {
  long line;
  std::string message;
};

/// A report function; ctx is a std::vector<Problem>.
inline void collect(void* ctx, long line, const char* message) {
  static_cast<std::vector<Problem>*>(ctx)->push_back({line, message});
}

/// "line: message" lines, for INFO().
inline std::string dump(const std::vector<Problem>& ps) {
  std::string s;
  for (const auto& p : ps) s += std::to_string(p.line) + ": " + p.message + "\n";
  return s;
}

}  // namespace objslam::test
