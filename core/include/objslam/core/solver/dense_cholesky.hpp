#pragma once
// In-place dense Cholesky of a symmetric positive-definite n x n matrix held
// in a caller-owned column-major buffer with leading dimension ld. The upper
// triangle is read and, on success, holds U = L^T; the strictly lower
// triangle is workspace (overwritten).
//
// Right-looking (outer-product) order: after pivot k, row k of U is copied
// into column k below the diagonal, so that every update of the trailing
// matrix is a contiguous axpy with independent multiply-adds. The former
// row-oriented (Cholesky-Banachiewicz) order ran one dependent dot product
// and one division per entry and was latency-bound (perf: a third of the
// solver's linear step at a 16-keyframe window). No allocation, fixed
// operation order (deterministic), no exceptions.
#include <Eigen/Core>
#include <cmath>

namespace objslam::dense {

/// Factorises A = U^T U in place. work: n doubles (the original diagonal).
/// Returns false (A partly overwritten) when a pivot is not positive, falls
/// below rel_pivot_tol times its original diagonal value, or is not finite.
inline bool cholesky_upper(double* A, int n, int ld, double* work, double rel_pivot_tol = 1e-13) {
  for (int i = 0; i < n; ++i) work[i] = A[static_cast<std::ptrdiff_t>(i) * ld + i];
  for (int k = 0; k < n; ++k) {
    double* ck = A + static_cast<std::ptrdiff_t>(k) * ld;
    const double s = ck[k];
    if (!(s > 0.0) || !std::isfinite(s) || !(s > rel_pivot_tol * work[k])) return false;
    const double d = std::sqrt(s);
    const double inv = 1.0 / d;
    ck[k] = d;
    for (int j = k + 1; j < n; ++j) {
      double& ukj = A[static_cast<std::ptrdiff_t>(j) * ld + k];
      ukj *= inv;
      ck[j] = ukj;  // row k of U, contiguous in column k's lower part
    }
    for (int j = k + 1; j < n; ++j) {
      double* cj = A + static_cast<std::ptrdiff_t>(j) * ld;
      const double ukj = ck[j];
      for (int i = k + 1; i <= j; ++i) cj[i] -= ck[i] * ukj;  // independent: vectorises
    }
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
