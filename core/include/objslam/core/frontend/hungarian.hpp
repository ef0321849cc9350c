#pragma once
// Linear sum assignment (Kuhn-Munkres / Hungarian method with potentials,
// O(n^2 m) for an n x m matrix, n <= m after an internal transpose), fixed
// capacity, no heap. Used by the SORT tracker (IoU) and the long-term
// association (paper Eq. (5)).
//
// A problem is a rows x cols matrix whose entries are either "allowed" with a
// finite value or "forbidden" (gated out). Two modes:
//  * kMaxCardinality: among the matchings of allowed entries with the largest
//    possible number of pairs, the one of best total (scipy's
//    linear_sum_assignment semantics, but infeasibility is not an error).
//  * kPartial: the matching of allowed entries of best total, where any row or
//    column may stay unassigned; an entry is only used when it improves the
//    total (value < 0 when minimising, > 0 when maximising; zero-valued
//    entries are never reported).
// Values are minimised or maximised. Non-finite values count as forbidden.
//
// The shortest-augmenting-path loop itself is lsap::solve_potentials, a
// template over the cost and the caller's storage: this fixed-capacity class
// and the evaluation's matching of any size (eval/src/match.cpp) share it.
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "objslam/core/capacity.hpp"
#include "objslam/core/status.hpp"

namespace objslam {

namespace lsap {

/// Storage of solve_potentials for an n x m problem (n <= m): each array has
/// at least m + 1 entries. p[j] (1-based) is the row assigned to column j, 0 = none.
struct Work {
  double* u;
  double* v;
  double* minv;
  std::int32_t* p;
  std::int32_t* way;
  std::uint8_t* used;
};

/// Kuhn-Munkres with potentials (shortest augmenting paths), O(n^2 m), on an
/// n x m problem (n <= m) whose cost(i, j) (1-based, finite) is minimised over
/// the assignments of every row. False when no augmenting column was found
/// (only with non-finite costs).
template <class Cost>
bool solve_potentials(std::size_t n, std::size_t m, const Cost& cost, const Work& w) {
  const double kInf = std::numeric_limits<double>::infinity();
  for (std::size_t j = 0; j <= m; ++j) {
    w.u[j] = 0.0;  // u has at least n+1 entries (n <= m)
    w.v[j] = 0.0;
    w.p[j] = 0;
    w.way[j] = 0;
  }
  for (std::size_t i = 1; i <= n; ++i) {
    w.p[0] = static_cast<std::int32_t>(i);
    std::size_t j0 = 0;
    for (std::size_t j = 0; j <= m; ++j) {
      w.minv[j] = kInf;
      w.used[j] = 0;
    }
    do {
      w.used[j0] = 1;
      const std::size_t i0 = static_cast<std::size_t>(w.p[j0]);
      double delta = kInf;
      std::size_t j1 = 0;
      for (std::size_t j = 1; j <= m; ++j) {
        if (w.used[j]) continue;
        const double cur = cost(i0, j) - w.u[i0] - w.v[j];
        if (cur < w.minv[j]) {
          w.minv[j] = cur;
          w.way[j] = static_cast<std::int32_t>(j0);
        }
        if (w.minv[j] < delta) {
          delta = w.minv[j];
          j1 = j;
        }
      }
      if (j1 == 0) return false;
      for (std::size_t j = 0; j <= m; ++j) {
        if (w.used[j]) {
          w.u[static_cast<std::size_t>(w.p[j])] += delta;
          w.v[j] -= delta;
        } else {
          w.minv[j] -= delta;
        }
      }
      j0 = j1;
    } while (w.p[j0] != 0);
    do {
      const std::size_t j1 = static_cast<std::size_t>(w.way[j0]);
      w.p[j0] = w.p[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  return true;
}

}  // namespace lsap

class Hungarian {
 public:
  static constexpr std::size_t kMaxSize =
      cap::kMaxTracks > cap::kMaxLandmarks
          ? (cap::kMaxTracks > cap::kMaxDetections ? cap::kMaxTracks : cap::kMaxDetections)
          : (cap::kMaxLandmarks > cap::kMaxDetections ? cap::kMaxLandmarks : cap::kMaxDetections);

  enum class Objective : std::uint8_t { kMinimise, kMaximise };
  enum class Mode : std::uint8_t { kMaxCardinality, kPartial };

  /// Starts a rows x cols problem with every entry forbidden.
  /// kCapacityExceeded when rows or cols > kMaxSize (the problem is then empty).
  Status reset(std::size_t rows, std::size_t cols);
  /// Allows entry (r, c) with value v (forbidden again when v is not finite).
  void set(std::size_t r, std::size_t c, double v);
  void forbid(std::size_t r, std::size_t c);
  bool allowed(std::size_t r, std::size_t c) const { return allowed_[r * kMaxSize + c] != 0; }
  double value(std::size_t r, std::size_t c) const { return val_[r * kMaxSize + c]; }
  std::size_t rows() const { return rows_; }
  std::size_t cols() const { return cols_; }

  /// Solves; row_to_col[r] = assigned column or -1 (array of at least rows()).
  /// *total (optional) = sum of the values of the reported pairs; *pairs the count.
  Status solve(Objective obj, Mode mode, std::int32_t* row_to_col, double* total = nullptr,
               std::size_t* pairs = nullptr);

 private:
  double cost(std::size_t i, std::size_t j) const;  // transformed cost, 1-based, n <= m layout

  std::array<double, kMaxSize * kMaxSize> val_{};
  std::array<std::uint8_t, kMaxSize * kMaxSize> allowed_{};
  std::size_t rows_ = 0, cols_ = 0;
  // Solver state (1-based, index 0 is the virtual row/column).
  std::array<double, kMaxSize + 1> u_{}, v_{}, minv_{};
  std::array<std::int32_t, kMaxSize + 1> p_{}, way_{};
  std::array<std::uint8_t, kMaxSize + 1> used_{};
  bool transposed_ = false;
  double sign_ = 1.0, shift_ = 0.0, big_ = 0.0;
  Mode mode_ = Mode::kPartial;
};

}  // namespace objslam
