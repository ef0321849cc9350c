#pragma once
// In-place dense Cholesky of a symmetric positive-definite n x n matrix held
// in a caller-owned column-major buffer with leading dimension ld (only the
// upper triangle is read and written: on success it holds U = L^T).
// Row-oriented (Cholesky-Banachiewicz) on the upper triangle so every inner
// product runs over contiguous memory. No allocation, fixed operation order
// (deterministic), no exceptions.
#include <Eigen/Core>
#include <cmath>

namespace objslam::dense {

/// Factorises A = U^T U in place. Returns false (A partly overwritten) when a
/// pivot is not positive, falls below rel_pivot_tol times its original
/// diagonal value, or is not finite.
inline bool cholesky_upper(double* A, int n, int ld, double rel_pivot_tol = 1e-13) {
  using Seg = Eigen::Map<const Eigen::VectorXd>;
  for (int i = 0; i < n; ++i) {
    double* ci = A + static_cast<std::ptrdiff_t>(i) * ld;  // column i: U(0..i, i)
    for (int j = 0; j < i; ++j) {
      const double* cj = A + static_cast<std::ptrdiff_t>(j) * ld;
      const double s = ci[j] - (j > 0 ? Seg(ci, j).dot(Seg(cj, j)) : 0.0);
      ci[j] = s / cj[j];
    }
    const double d0 = ci[i];
    const double s = d0 - (i > 0 ? Seg(ci, i).squaredNorm() : 0.0);
    if (!(s > 0.0) || !std::isfinite(s) || !(s > rel_pivot_tol * d0)) return false;
    ci[i] = std::sqrt(s);
  }
  return true;
}

/// Solves U^T U x = b in place (b becomes x) with the factor of cholesky_upper.
inline void cholesky_solve_upper(const double* U, int n, int ld, double* b) {
  using Seg = Eigen::Map<const Eigen::VectorXd>;
  // U^T y = b (forward): y_i = (b_i - U(0..i-1, i) . y(0..i-1)) / U_ii
  for (int i = 0; i < n; ++i) {
    const double* ci = U + static_cast<std::ptrdiff_t>(i) * ld;
    const double s = b[i] - (i > 0 ? Seg(ci, i).dot(Seg(b, i)) : 0.0);
    b[i] = s / ci[i];
  }
  // U x = y (backward, column-oriented): x_i = y_i / U_ii; y(0..i-1) -= U(0..i-1, i) x_i
  for (int i = n - 1; i >= 0; --i) {
    const double* ci = U + static_cast<std::ptrdiff_t>(i) * ld;
    const double xi = b[i] / ci[i];
    b[i] = xi;
    for (int k = 0; k < i; ++k) b[k] -= ci[k] * xi;
  }
}

}  // namespace objslam::dense
