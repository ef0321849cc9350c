#include "objslam/core/frontend/hungarian.hpp"

#include <cmath>
#include <limits>

namespace objslam {

Status Hungarian::reset(std::size_t rows, std::size_t cols) {
  if (rows > kMaxSize || cols > kMaxSize) {
    rows_ = cols_ = 0;
    return Status::kCapacityExceeded;
  }
  rows_ = rows;
  cols_ = cols;
  for (std::size_t r = 0; r < rows; ++r)
    for (std::size_t c = 0; c < cols; ++c) {
      allowed_[r * kMaxSize + c] = 0;
      val_[r * kMaxSize + c] = 0.0;
    }
  return Status::kOk;
}

void Hungarian::set(std::size_t r, std::size_t c, double v) {
  if (r >= rows_ || c >= cols_) return;
  const bool ok = std::isfinite(v);
  allowed_[r * kMaxSize + c] = ok ? 1 : 0;
  val_[r * kMaxSize + c] = ok ? v : 0.0;
}

void Hungarian::forbid(std::size_t r, std::size_t c) {
  if (r >= rows_ || c >= cols_) return;
  allowed_[r * kMaxSize + c] = 0;
  val_[r * kMaxSize + c] = 0.0;
}

// Cost of (i, j), 1-based, in the solver's layout (n rows <= m columns).
double Hungarian::cost(std::size_t i, std::size_t j) const {
  const std::size_t r = transposed_ ? j - 1 : i - 1;
  const std::size_t c = transposed_ ? i - 1 : j - 1;
  const std::size_t k = r * kMaxSize + c;
  if (mode_ == Mode::kPartial) {
    if (!allowed_[k]) return 0.0;
    const double x = sign_ * val_[k];
    return x < 0.0 ? x : 0.0;
  }
  if (!allowed_[k]) return big_;
  return sign_ * val_[k] - shift_;
}

Status Hungarian::solve(Objective obj, Mode mode, std::int32_t* row_to_col, double* total,
                        std::size_t* pairs) {
  if (total) *total = 0.0;
  if (pairs) *pairs = 0;
  if (!row_to_col) return Status::kInvalidInput;
  for (std::size_t r = 0; r < rows_; ++r) row_to_col[r] = -1;
  if (rows_ == 0 || cols_ == 0) return Status::kOk;

  mode_ = mode;
  sign_ = obj == Objective::kMaximise ? -1.0 : 1.0;
  transposed_ = rows_ > cols_;
  const std::size_t n = transposed_ ? cols_ : rows_;
  const std::size_t m = transposed_ ? rows_ : cols_;

  if (mode == Mode::kMaxCardinality) {
    // Shift allowed costs to [0, R]; forbidden entries cost big_ > n * R, so
    // one forbidden pair more always costs more than any allowed re-arrangement.
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    bool any = false;
    for (std::size_t r = 0; r < rows_; ++r)
      for (std::size_t c = 0; c < cols_; ++c)
        if (allowed_[r * kMaxSize + c]) {
          const double x = sign_ * val_[r * kMaxSize + c];
          lo = x < lo ? x : lo;
          hi = x > hi ? x : hi;
          any = true;
        }
    if (!any) return Status::kOk;
    shift_ = lo;
    big_ = (hi - lo + 1.0) * static_cast<double>(n + 1);
  }

  const lsap::Work w{u_.data(), v_.data(), minv_.data(), p_.data(), way_.data(), used_.data()};
  auto cost_ij = [this](std::size_t i, std::size_t j) { return cost(i, j); };
  if (!lsap::solve_potentials(n, m, cost_ij, w)) return Status::kIllConditioned;  // cannot happen with finite costs

  double sum = 0.0;
  std::size_t count = 0;
  for (std::size_t j = 1; j <= m; ++j) {
    if (p_[j] == 0) continue;
    const std::size_t i = static_cast<std::size_t>(p_[j]);
    const std::size_t r = transposed_ ? j - 1 : i - 1;
    const std::size_t c = transposed_ ? i - 1 : j - 1;
    const std::size_t k = r * kMaxSize + c;
    if (!allowed_[k]) continue;
    if (mode == Mode::kPartial && !(sign_ * val_[k] < 0.0)) continue;
    row_to_col[r] = static_cast<std::int32_t>(c);
    sum += val_[k];
    ++count;
  }
  if (total) *total = sum;
  if (pairs) *pairs = count;
  return Status::kOk;
}

}  // namespace objslam
