#include "objslam/core/solver/kernels.hpp"

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define OBJSLAM_KERNELS_AVX2 1
#endif

namespace objslam::dense {
namespace {

void update4_portable(double* __restrict c, const double* __restrict p0, const double* __restrict p1,
                      const double* __restrict p2, const double* __restrict p3, double u0, double u1, double u2,
                      double u3, int i0, int i1) {
  for (int i = i0; i <= i1; ++i) c[i] = (((c[i] - p0[i] * u0) - p1[i] * u1) - p2[i] * u2) - p3[i] * u3;
}

void schur_pair_portable(const double* __restrict zb, const double* __restrict za, double* __restrict out, int ld) {
  for (int j = 0; j < 6; ++j) {
    double acc[6];
    for (int i = 0; i < 6; ++i) acc[i] = zb[i] * za[j];
    for (int r = 1; r < 9; ++r)
      for (int i = 0; i < 6; ++i) acc[i] += zb[6 * r + i] * za[6 * r + j];
    double* o = out + static_cast<long>(j) * ld;
    for (int i = 0; i < 6; ++i) o[i] -= acc[i];
  }
}

void forward_zt_portable(const double* __restrict L, const double* __restrict inv_diag, const double* __restrict H,
                         double* __restrict Zt) {
  for (int r = 0; r < 9; ++r)
    for (int i = 0; i < 6; ++i) {
      double z = H[6 * r + i];
      for (int k = 0; k < r; ++k) z = z - L[r + 9 * k] * Zt[6 * k + i];
      Zt[6 * r + i] = z * inv_diag[r];
    }
}

// Column j of [Jx | Jq] (j < 15) or r (j = 15), entry k.
inline double box_col(const double* Jx, const double* Jq, const double* r, int j, int k) {
  return j < 6 ? Jx[4 * j + k] : j < 15 ? Jq[4 * (j - 6) + k] : r[k];
}

// Entry (i, j) of [Jx | Jq]^T [Jx | Jq | r] into the five outputs.
inline void box_put(int i, int j, double v, double* xx, double* xr, double* xq, double* qq, double* qr) {
  if (j < 6) {
    if (i < 6) xx[6 * j + i] = v;
  } else if (j < 15) {
    if (i < 6) xq[6 * (j - 6) + i] = v;
    else qq[9 * (j - 6) + (i - 6)] = v;
  } else {
    if (i < 6) xr[i] = v;
    else qr[i - 6] = v;
  }
}

void box_products_portable(const double* Jx, const double* Jq, const double* r, double* xx, double* xr, double* xq,
                           double* qq, double* qr) {
  for (int j = 0; j < 16; ++j) {
    const int rows = j < 6 ? 6 : 15;
    for (int i = 0; i < rows; ++i) {
      const double v = (box_col(Jx, Jq, r, i, 0) * box_col(Jx, Jq, r, j, 0) +
                        box_col(Jx, Jq, r, i, 2) * box_col(Jx, Jq, r, j, 2)) +
                       (box_col(Jx, Jq, r, i, 1) * box_col(Jx, Jq, r, j, 1) +
                        box_col(Jx, Jq, r, i, 3) * box_col(Jx, Jq, r, j, 3));
      box_put(i, j, v, xx, xr, xq, qq, qr);
    }
  }
}

#ifdef OBJSLAM_KERNELS_AVX2
// Rows of J = [Jx | Jq] (15 columns, padded to 16) as four contiguous
// vectors; each output column is then four products and three additions per
// four rows, in the order of the portable variant.
__attribute__((target("avx2"))) void box_products_avx2(const double* Jx, const double* Jq, const double* r,
                                                       double* xx, double* xr, double* xq, double* qq, double* qr) {
  alignas(32) double R[4][16];
  for (int k = 0; k < 4; ++k) {
    for (int i = 0; i < 6; ++i) R[k][i] = Jx[4 * i + k];
    for (int i = 0; i < 9; ++i) R[k][6 + i] = Jq[4 * i + k];
    R[k][15] = 0.0;
  }
  alignas(32) double T[16 * 16];
  for (int j = 0; j < 16; ++j) {
    const double* b = j < 6 ? Jx + 4 * j : j < 15 ? Jq + 4 * (j - 6) : r;
    const __m256d b0 = _mm256_broadcast_sd(b), b1 = _mm256_broadcast_sd(b + 1), b2 = _mm256_broadcast_sd(b + 2),
                  b3 = _mm256_broadcast_sd(b + 3);
    const int chunks = j < 6 ? 2 : 4;
    for (int c = 0; c < chunks; ++c) {
      const __m256d e = _mm256_add_pd(_mm256_mul_pd(_mm256_load_pd(R[0] + 4 * c), b0),
                                      _mm256_mul_pd(_mm256_load_pd(R[2] + 4 * c), b2));
      const __m256d o = _mm256_add_pd(_mm256_mul_pd(_mm256_load_pd(R[1] + 4 * c), b1),
                                      _mm256_mul_pd(_mm256_load_pd(R[3] + 4 * c), b3));
      _mm256_store_pd(T + 16 * j + 4 * c, _mm256_add_pd(e, o));
    }
  }
  for (int j = 0; j < 6; ++j)
    for (int i = 0; i < 6; ++i) xx[6 * j + i] = T[16 * j + i];
  for (int j = 6; j < 15; ++j) {
    for (int i = 0; i < 6; ++i) xq[6 * (j - 6) + i] = T[16 * j + i];
    for (int i = 6; i < 15; ++i) qq[9 * (j - 6) + (i - 6)] = T[16 * j + i];
  }
  for (int i = 0; i < 6; ++i) xr[i] = T[16 * 15 + i];
  for (int i = 6; i < 15; ++i) qr[i - 6] = T[16 * 15 + i];
}

__attribute__((target("avx2"))) void update4_avx2(double* c, const double* p0, const double* p1, const double* p2,
                                                  const double* p3, double u0, double u1, double u2, double u3,
                                                  int i0, int i1) {
  const __m256d v0 = _mm256_set1_pd(u0), v1 = _mm256_set1_pd(u1), v2 = _mm256_set1_pd(u2),
                v3 = _mm256_set1_pd(u3);
  int i = i0;
  for (; i + 3 <= i1; i += 4) {
    __m256d x = _mm256_loadu_pd(c + i);
    x = _mm256_sub_pd(x, _mm256_mul_pd(_mm256_loadu_pd(p0 + i), v0));
    x = _mm256_sub_pd(x, _mm256_mul_pd(_mm256_loadu_pd(p1 + i), v1));
    x = _mm256_sub_pd(x, _mm256_mul_pd(_mm256_loadu_pd(p2 + i), v2));
    x = _mm256_sub_pd(x, _mm256_mul_pd(_mm256_loadu_pd(p3 + i), v3));
    _mm256_storeu_pd(c + i, x);
  }
  for (; i <= i1; ++i) c[i] = (((c[i] - p0[i] * u0) - p1[i] * u1) - p2[i] * u2) - p3[i] * u3;
}

// The whole 6x6 accumulator stays in registers: rows 0-3 of each column in a
// 256-bit register, rows 4-5 in a 128-bit one (12 of the 16).
__attribute__((target("avx2"))) void schur_pair_avx2(const double* zb, const double* za, double* out, int ld) {
  __m256d lo[6];
  __m128d hi[6];
  {
    const __m256d zl = _mm256_loadu_pd(zb);
    const __m128d zh = _mm_loadu_pd(zb + 4);
    for (int j = 0; j < 6; ++j) {
      const __m256d s = _mm256_broadcast_sd(za + j);
      lo[j] = _mm256_mul_pd(zl, s);
      hi[j] = _mm_mul_pd(zh, _mm256_castpd256_pd128(s));
    }
  }
  for (int r = 1; r < 9; ++r) {
    const __m256d zl = _mm256_loadu_pd(zb + 6 * r);
    const __m128d zh = _mm_loadu_pd(zb + 6 * r + 4);
    for (int j = 0; j < 6; ++j) {
      // One broadcast load serves both halves (its low 128 bits).
      const __m256d s = _mm256_broadcast_sd(za + 6 * r + j);
      lo[j] = _mm256_add_pd(lo[j], _mm256_mul_pd(zl, s));
      hi[j] = _mm_add_pd(hi[j], _mm_mul_pd(zh, _mm256_castpd256_pd128(s)));
    }
  }
  for (int j = 0; j < 6; ++j) {
    double* o = out + static_cast<long>(j) * ld;
    _mm256_storeu_pd(o, _mm256_sub_pd(_mm256_loadu_pd(o), lo[j]));
    _mm_storeu_pd(o + 4, _mm_sub_pd(_mm_loadu_pd(o + 4), hi[j]));
  }
}

// Column r of Zt in one 256-bit and one 128-bit register, the factor's entry
// L(r, k) broadcast once for both.
__attribute__((target("avx2"))) void forward_zt_avx2(const double* L, const double* inv_diag, const double* H,
                                                     double* Zt) {
  for (int r = 0; r < 9; ++r) {
    __m256d lo = _mm256_loadu_pd(H + 6 * r);
    __m128d hi = _mm_loadu_pd(H + 6 * r + 4);
    for (int k = 0; k < r; ++k) {
      const __m256d s = _mm256_broadcast_sd(L + r + 9 * k);
      lo = _mm256_sub_pd(lo, _mm256_mul_pd(_mm256_loadu_pd(Zt + 6 * k), s));
      hi = _mm_sub_pd(hi, _mm_mul_pd(_mm_loadu_pd(Zt + 6 * k + 4), _mm256_castpd256_pd128(s)));
    }
    const __m256d d = _mm256_broadcast_sd(inv_diag + r);
    _mm256_storeu_pd(Zt + 6 * r, _mm256_mul_pd(lo, d));
    _mm_storeu_pd(Zt + 6 * r + 4, _mm_mul_pd(hi, _mm256_castpd256_pd128(d)));
  }
}
#endif

const Kernels kPortable{&update4_portable, &schur_pair_portable, &box_products_portable, &forward_zt_portable,
                        "portable"};
#ifdef OBJSLAM_KERNELS_AVX2
const Kernels kAvx2{&update4_avx2, &schur_pair_avx2, &box_products_avx2, &forward_zt_avx2, "avx2"};
#endif

}  // namespace

const Kernels& portable_kernels() { return kPortable; }

const Kernels* avx2_kernels() {
#ifdef OBJSLAM_KERNELS_AVX2
  // libgcc's CPU model checks the OS's AVX state saving (XGETBV) too.
  static const bool has = __builtin_cpu_supports("avx2");
  return has ? &kAvx2 : nullptr;
#else
  return nullptr;
#endif
}

const Kernels& kernels() {
  static const Kernels* const k = avx2_kernels() ? avx2_kernels() : &kPortable;
  return *k;
}

}  // namespace objslam::dense
