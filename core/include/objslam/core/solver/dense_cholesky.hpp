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

#include "objslam/core/solver/kernels.hpp"

namespace objslam::dense {

/// Factorises A = U^T U in place. work: n doubles (the original diagonal).
/// Returns false (A partly overwritten) when a pivot is not positive, falls
/// below rel_pivot_tol times its original diagonal value, or is not finite.
///
/// Blocked in panels of four pivots. Within a panel the pivots are taken one
/// by one (right-looking) over the panel's rows only; the trailing matrix then
/// receives the panel's four rank-1 updates in one pass. Every entry sees the
/// same operations in the same order as the unblocked algorithm, so the
/// factor is bit-identical to it.
inline bool cholesky_upper(double* A, int n, int ld, double* work, double rel_pivot_tol = 1e-13) {
  constexpr int kPanel = 4;
  // The panel's trailing update reads and writes each entry once per four
  // pivots: the rank-1 form was load/store-bound (callgrind: 5.5
  // instructions per multiply-add, a fifth of optimize()).
  const auto update4 = kernels().update4;
  const auto col = [A, ld](int j) { return A + static_cast<std::ptrdiff_t>(j) * ld; };
  for (int i = 0; i < n; ++i) work[i] = col(i)[i];
  for (int k0 = 0; k0 < n; k0 += kPanel) {
    const int k1 = k0 + kPanel < n ? k0 + kPanel : n;  // panel rows [k0, k1)
    for (int k = k0; k < k1; ++k) {
      double* ck = col(k);
      const double s = ck[k];
      if (!(s > 0.0) || !std::isfinite(s) || !(s > rel_pivot_tol * work[k])) return false;
      const double d = std::sqrt(s);
      const double inv = 1.0 / d;
      ck[k] = d;
      for (int j = k + 1; j < n; ++j) {
        double& ukj = col(j)[k];
        ukj *= inv;
        ck[j] = ukj;  // row k of U, contiguous in column k's lower part
      }
      // The rest of the panel's rows (k < i < k1, i <= j).
      for (int j = k + 1; j < n; ++j) {
        double* cj = col(j);
        const double ukj = ck[j];
        const int iend = j < k1 - 1 ? j : k1 - 1;
        for (int i = k + 1; i <= iend; ++i) cj[i] -= ck[i] * ukj;
      }
    }
    // Trailing rows and columns (>= k1) by the whole panel.
    if (k1 - k0 == kPanel) {
      const double* p0 = col(k0);
      const double* p1 = col(k0 + 1);
      const double* p2 = col(k0 + 2);
      const double* p3 = col(k0 + 3);
      for (int j = k1; j < n; ++j) update4(col(j), p0, p1, p2, p3, p0[j], p1[j], p2[j], p3[j], k1, j);
    } else {
      for (int j = k1; j < n; ++j) {
        double* cj = col(j);
        for (int k = k0; k < k1; ++k) {
          const double* ck = col(k);
          const double ukj = ck[j];
          for (int i = k1; i <= j; ++i) cj[i] -= ck[i] * ukj;
        }
      }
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
