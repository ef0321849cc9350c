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
#include <array>
#include <cstddef>
#include <cstdint>

#include "objslam/core/capacity.hpp"
#include "objslam/core/status.hpp"

namespace objslam {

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
