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
///
/// The panel's rows of a column depend only on that column and on the
/// panel's pivot columns, so each column is finished in turn: its four panel
/// rows (a 4x4 triangular solve, unrolled), then its trailing rows by the
/// rank-4 kernel. Done pivot by pivot over all columns instead, the panel rows
/// were loops of 0-3 iterations (callgrind: as many instructions as the
/// trailing update itself).
inline bool cholesky_upper(double* A, int n, int ld, double* work, double rel_pivot_tol = 1e-13) {
  constexpr int kPanel = 4;
  // The panel's trailing update reads and writes each entry once per four
  // pivots: the rank-1 form was load/store-bound (callgrind: 5.5
  // instructions per multiply-add, a fifth of optimize()).
  const auto update4 = kernels().update4;
  const auto col = [A, ld](int j) { return A + static_cast<std::ptrdiff_t>(j) * ld; };
  for (int i = 0; i < n; ++i) work[i] = col(i)[i];
  double inv[kPanel];
  for (int k0 = 0; k0 < n; k0 += kPanel) {
    const int k1 = k0 + kPanel < n ? k0 + kPanel : n;  // panel rows [k0, k1)
    // The panel's own columns, each with the pivots before it, then its pivot.
    for (int j = k0; j < k1; ++j) {
      double* cj = col(j);
      for (int k = k0; k < j; ++k) {
        double* ck = col(k);
        const double ukj = cj[k] * inv[k - k0];
        cj[k] = ukj;
        ck[j] = ukj;  // row k of U, contiguous in column k's lower part
        for (int i = k + 1; i <= j; ++i) cj[i] -= ck[i] * ukj;
      }
      const double s = cj[j];
      if (!(s > 0.0) || !std::isfinite(s) || !(s > rel_pivot_tol * work[j])) return false;
      const double d = std::sqrt(s);
      inv[j - k0] = 1.0 / d;
      cj[j] = d;
    }
    // A panel of fewer than four pivots is the last one (k1 == n): no trailing columns.
    if (k1 - k0 == kPanel) {
      double* p0 = col(k0);
      double* p1 = col(k0 + 1);
      double* p2 = col(k0 + 2);
      double* p3 = col(k0 + 3);
      for (int j = k1; j < n; ++j) {
        double* c = col(j) + k0;
        const double u0 = c[0] * inv[0];
        double a1 = c[1] - p0[k0 + 1] * u0;
        double a2 = c[2] - p0[k0 + 2] * u0;
        double a3 = c[3] - p0[k0 + 3] * u0;
        const double u1 = a1 * inv[1];
        a2 = a2 - p1[k0 + 2] * u1;
        a3 = a3 - p1[k0 + 3] * u1;
        const double u2 = a2 * inv[2];
        a3 = a3 - p2[k0 + 3] * u2;
        const double u3 = a3 * inv[3];
        c[0] = u0;
        c[1] = u1;
        c[2] = u2;
        c[3] = u3;
        p0[j] = u0;
        p1[j] = u1;
        p2[j] = u2;
        p3[j] = u3;
        // Trailing rows k1..j: every p_m[i] (i <= j) is final by now.
        update4(col(j), p0, p1, p2, p3, u0, u1, u2, u3, k1, j);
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
  // U x = y (backward, column-oriented): x_i = y_i / U_ii; y(0..i-1) -= U(0..i-1, i) x_i.
  // Four columns at a time: their own rows first, then rows 0..i-4 by the
  // rank-4 kernel, which subtracts the four terms in the same order
  // (c0 x0 first), so every b[k] gets the operations of the one-column loop
  // below (callgrind: that loop, scalar, was 2 % of solve_step).
  const auto update4 = kernels().update4;
  int i = n - 1;
  for (; i >= 3; i -= 4) {
    const double* c0 = U + static_cast<std::ptrdiff_t>(i) * ld;
    const double* c1 = c0 - ld;
    const double* c2 = c1 - ld;
    const double* c3 = c2 - ld;
    const double x0 = b[i] / c0[i];
    b[i] = x0;
    b[i - 1] -= c0[i - 1] * x0;
    b[i - 2] -= c0[i - 2] * x0;
    b[i - 3] -= c0[i - 3] * x0;
    const double x1 = b[i - 1] / c1[i - 1];
    b[i - 1] = x1;
    b[i - 2] -= c1[i - 2] * x1;
    b[i - 3] -= c1[i - 3] * x1;
    const double x2 = b[i - 2] / c2[i - 2];
    b[i - 2] = x2;
    b[i - 3] -= c2[i - 3] * x2;
    const double x3 = b[i - 3] / c3[i - 3];
    b[i - 3] = x3;
    if (i >= 4) update4(b, c0, c1, c2, c3, x0, x1, x2, x3, 0, i - 4);
  }
  for (; i >= 0; --i) {
    const double* ci = U + static_cast<std::ptrdiff_t>(i) * ld;
    const double xi = b[i] / ci[i];
    b[i] = xi;
    for (int k = 0; k < i; ++k) b[k] -= ci[k] * xi;
  }
}

}  // namespace objslam::dense
