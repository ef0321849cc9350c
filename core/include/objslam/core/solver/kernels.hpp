#pragma once
// The solver's two innermost loops, behind a table chosen once per process:
// the dense Cholesky's rank-4 trailing update and the Schur complement's 6x6
// pair product. On x86-64 CPUs with AVX2 they run as 4-wide AVX2 code, else
// as portable C++ (also the aarch64/armhf build). Both variants perform the
// same IEEE operations in the same order on every element (multiplies and
// subtractions or additions, no fused multiply-add: -ffp-contract=off and
// the AVX2 variant does not enable FMA), so results are bit-identical on
// every machine; core_test_dense_cholesky checks this where AVX2 exists.
// Why: callgrind on objslam-bench-solver put these two loops at 2.6 and
// 2.3 instructions per multiply-add in SSE2 code (the x86-64 baseline),
// together 40 % of optimize().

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
  const char* name;
};

/// The table used by the solver: AVX2 when the CPU has it, else portable.
const Kernels& kernels();
/// The portable table.
const Kernels& portable_kernels();
/// The AVX2 table, or nullptr when this CPU (or build target) has none.
const Kernels* avx2_kernels();

}  // namespace objslam::dense
