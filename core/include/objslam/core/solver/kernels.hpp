#pragma once
// The solver's innermost loops, behind a table chosen once per process:
// the dense Cholesky's rank-4 trailing update, the Schur complement's 6x6
// pair product and the Jacobian products of a box term. On x86-64 CPUs with AVX2 they run as 4-wide AVX2 code, else
// as portable C++ (also the aarch64/armhf build). Both variants perform the
// same IEEE operations in the same order on every element (multiplies and
// subtractions or additions, no fused multiply-add: -ffp-contract=off and
// the AVX2 variant does not enable FMA), so results are bit-identical on
// every machine; core_test_dense_cholesky checks this where AVX2 exists.
// Why: callgrind on objslam-bench-solver put these two loops at 2.6 and
// 2.3 instructions per multiply-add in SSE2 code (the x86-64 baseline),
// together 40 % of optimize(). The third entry, the Jacobian products of a
// box term (744 multiply-adds), ran at 2.5 instructions per multiply-add in
// Eigen's SSE2 code, 9 % of objslam-bench-solver.

namespace objslam::dense {

struct Kernels {
  /// c[i] = (((c[i] - p0[i] u0) - p1[i] u1) - p2[i] u2) - p3[i] u3 for i0 <= i <= i1.
  /// The five arrays must not overlap on that range.
  void (*update4)(double* c, const double* p0, const double* p1, const double* p2, const double* p3, double u0,
                  double u1, double u2, double u3, int i0, int i1);
  /// out(i, j) -= sum_r Zb(i, r) Za(j, r) for the 6x6 block at out (column-major, leading dimension ld);
  /// Zb, Za: 6x9 column-major. Per entry: acc = Zb(i,0) Za(j,0), then acc += Zb(i,r) Za(j,r) for
  /// r = 1..8, then out -= acc.
  void (*schur_pair)(const double* Zb, const double* Za, double* out, int ld);
  /// The normal-equation products of one box term: Jx (4x6), Jq (4x9) and r
  /// (4), all column-major; out: xx = Jx^T Jx (6x6), xr = Jx^T r (6),
  /// xq = Jx^T Jq (6x9), qq = Jq^T Jq (9x9), qr = Jq^T r (9), column-major.
  /// Per entry, with u, v the two columns: (u0 v0 + u2 v2) + (u1 v1 + u3 v3),
  /// the order in which Eigen's coefficient-based products of depth 4 sum
  /// (SSE2 and NEON alike: a two-lane packet reduction), so these are the bits
  /// the solver had from Eigen.
  void (*box_products)(const double* Jx, const double* Jq, const double* r, double* xx, double* xr, double* xq,
                       double* qq, double* qr);
  /// Z^T = (L^-1 H)^T for one observation: L the 9x9 lower Cholesky factor
  /// (column-major, only the strict lower triangle read), inv_diag its
  /// reciprocal pivots, H and Zt 6x9 column-major (H = H_pl, Zt its
  /// substitution; they must not overlap). Per entry, for column r:
  /// z = H(i, r), then z = z - L(r, k) Zt(i, k) for k = 0..r-1, then
  /// Zt(i, r) = z * inv_diag(r): the operations of the solver's former Eigen
  /// column loop (Zt.col(r) -= L(r, k) * Zt.col(k); Zt.col(r) *= inv_diag(r)).
  void (*forward_zt)(const double* L, const double* inv_diag, const double* H, double* Zt);
  const char* name;
};

/// The table used by the solver: AVX2 when the CPU has it, else portable.
const Kernels& kernels();
/// The portable table.
const Kernels& portable_kernels();
/// The AVX2 table, or nullptr when this CPU (or build target) has none.
const Kernels* avx2_kernels();

}  // namespace objslam::dense
