// The blocked dense Cholesky (dense_cholesky.hpp) against the unblocked
// right-looking algorithm it replaced: bit-identical factors for every size
// around the panel width, so blocking changes no solver result.
#include <catch2/catch.hpp>

#include <Eigen/Cholesky>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "objslam/core/solver/dense_cholesky.hpp"
#include "objslam/core/solver/kernels.hpp"

namespace {

// The unblocked reference: after pivot k, one rank-1 update of the trailing
// upper triangle per pivot.
bool reference_cholesky(double* A, int n, int ld) {
  for (int k = 0; k < n; ++k) {
    double* ck = A + static_cast<std::ptrdiff_t>(k) * ld;
    if (!(ck[k] > 0.0)) return false;
    const double d = std::sqrt(ck[k]);
    const double inv = 1.0 / d;
    ck[k] = d;
    for (int j = k + 1; j < n; ++j) {
      double& ukj = A[static_cast<std::ptrdiff_t>(j) * ld + k];
      ukj *= inv;
      ck[j] = ukj;
    }
    for (int j = k + 1; j < n; ++j) {
      double* cj = A + static_cast<std::ptrdiff_t>(j) * ld;
      for (int i = k + 1; i <= j; ++i) cj[i] -= ck[i] * ck[j];
    }
  }
  return true;
}

std::vector<double> spd(int n, int ld, std::mt19937_64* rng) {
  std::normal_distribution<double> N(0.0, 1.0);
  std::vector<double> M(static_cast<std::size_t>(n) * n);
  for (double& v : M) v = N(*rng);
  std::vector<double> A(static_cast<std::size_t>(ld) * n, 0.0);
  for (int c = 0; c < n; ++c)
    for (int r = 0; r <= c; ++r) {
      double s = r == c ? 1.0 : 0.0;
      for (int k = 0; k < n; ++k) s += M[static_cast<std::size_t>(r) * n + k] * M[static_cast<std::size_t>(c) * n + k];
      A[static_cast<std::size_t>(c) * ld + r] = s;
    }
  return A;
}

}  // namespace

TEST_CASE("blocked dense Cholesky is bit-identical to the unblocked one", "[solver]") {
  std::mt19937_64 rng(11);
  for (int n : {1, 2, 3, 4, 5, 7, 8, 9, 13, 48, 95, 96}) {
    const int ld = n + 5;
    const std::vector<double> A = spd(n, ld, &rng);
    std::vector<double> blocked = A, ref = A;
    std::vector<double> work(static_cast<std::size_t>(n));
    REQUIRE(objslam::dense::cholesky_upper(blocked.data(), n, ld, work.data()));
    REQUIRE(reference_cholesky(ref.data(), n, ld));
    INFO("n = " << n);
    // The upper triangle (the factor) must agree to the bit.
    for (int c = 0; c < n; ++c)
      for (int r = 0; r <= c; ++r) {
        const std::size_t i = static_cast<std::size_t>(c) * ld + r;
        REQUIRE(std::memcmp(&blocked[i], &ref[i], sizeof(double)) == 0);
      }
  }
}

TEST_CASE("blocked dense Cholesky refuses a matrix that is not positive definite in a later panel",
          "[solver]") {
  std::mt19937_64 rng(5);
  const int n = 11, ld = 11;
  std::vector<double> A = spd(n, ld, &rng);
  // Make the trailing 2x2 indefinite after elimination: a huge off-diagonal
  // between pivots 9 and 10 (both in the last, partial panel).
  A[static_cast<std::size_t>(10) * ld + 9] = 1e6;
  std::vector<double> work(n);
  REQUIRE_FALSE(objslam::dense::cholesky_upper(A.data(), n, ld, work.data()));
}

TEST_CASE("AVX2 and portable solver kernels give bit-identical results", "[solver]") {
  using objslam::dense::Kernels;
  const Kernels& portable = objslam::dense::portable_kernels();
  const Kernels* avx2 = objslam::dense::avx2_kernels();
  INFO("kernels in use: " << objslam::dense::kernels().name);
  if (!avx2) {
    WARN("this CPU/build has no AVX2 kernels: only the portable table is used, nothing to compare");
    REQUIRE(&objslam::dense::kernels() == &portable);
    return;
  }
  REQUIRE(&objslam::dense::kernels() == avx2);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> N(0.0, 1.0);
  // update4 over every start/end alignment and length 0..13.
  for (int i0 = 0; i0 < 4; ++i0)
    for (int len = 0; len < 14; ++len) {
      std::vector<double> p(5 * 20);
      for (double& v : p) v = N(rng);
      std::vector<double> a = p, b = p;
      const double u[4] = {N(rng), N(rng), N(rng), N(rng)};
      const auto run = [&](const Kernels& k, std::vector<double>& x) {
        k.update4(x.data(), x.data() + 20, x.data() + 40, x.data() + 60, x.data() + 80, u[0], u[1], u[2], u[3], i0,
                  i0 + len - 1);
      };
      run(portable, a);
      run(*avx2, b);
      REQUIRE(std::memcmp(a.data(), b.data(), sizeof(double) * a.size()) == 0);
      // The range was updated (the test sees the kernels act at all).
      if (len > 0) REQUIRE(a[static_cast<std::size_t>(i0)] != p[static_cast<std::size_t>(i0)]);
    }
  // schur_pair into a block of a larger matrix.
  for (int t = 0; t < 50; ++t) {
    std::vector<double> zb(54), za(54), S(8 * 7);
    for (double& v : zb) v = N(rng);
    for (double& v : za) v = N(rng);
    for (double& v : S) v = N(rng);
    std::vector<double> a = S, b = S;
    portable.schur_pair(zb.data(), za.data(), a.data() + 1, 8);
    avx2->schur_pair(zb.data(), za.data(), b.data() + 1, 8);
    REQUIRE(std::memcmp(a.data(), b.data(), sizeof(double) * a.size()) == 0);
    // and against the definition, to rounding
    for (int j = 0; j < 6; ++j)
      for (int i = 0; i < 6; ++i) {
        double acc = 0;
        for (int r = 0; r < 9; ++r) acc += zb[static_cast<std::size_t>(6 * r + i)] * za[static_cast<std::size_t>(6 * r + j)];
        const std::size_t at = static_cast<std::size_t>(1 + j * 8 + i);
        REQUIRE(std::fabs(a[at] - (S[at] - acc)) <= 1e-12 * (1.0 + std::fabs(acc)));
      }
  }
}

TEST_CASE("forward_zt kernels have the bits of the former Eigen column loop", "[solver]") {
  // Zt = (L^-1 H)^T for a 9x9 Cholesky factor L and a 6x9 H, as the solver
  // formed it with Eigen before the kernel: every entry must match.
  using Mat69 = Eigen::Matrix<double, 6, 9>;
  using Mat9 = Eigen::Matrix<double, 9, 9>;
  std::mt19937_64 rng(17);
  std::normal_distribution<double> N(0.0, 1.0);
  const objslam::dense::Kernels* tables[2] = {&objslam::dense::portable_kernels(), objslam::dense::avx2_kernels()};
  for (int t = 0; t < 500; ++t) {
    Mat9 B;
    for (int i = 0; i < 81; ++i) B.data()[i] = N(rng);
    const Mat9 A = B * B.transpose() + 0.1 * Mat9::Identity();
    const Eigen::LLT<Mat9> llt(A);
    REQUIRE(llt.info() == Eigen::Success);
    const Mat9& Lm = llt.matrixLLT();
    Eigen::Matrix<double, 9, 1> inv_diag;
    for (int r = 0; r < 9; ++r) inv_diag(r) = 1.0 / Lm(r, r);
    Mat69 H;
    for (int i = 0; i < 54; ++i) H.data()[i] = N(rng) * std::exp(2.0 * N(rng));
    if (t % 5 == 0) H.col(t % 9).setZero();
    Mat69 ref = H;
    for (int r = 0; r < 9; ++r) {
      for (int k = 0; k < r; ++k) ref.col(r) -= Lm(r, k) * ref.col(k);
      ref.col(r) *= inv_diag(r);
    }
    for (const objslam::dense::Kernels* k : tables) {
      if (!k) continue;
      Mat69 Zt;
      Zt.setConstant(7.0);
      k->forward_zt(Lm.data(), inv_diag.data(), H.data(), Zt.data());
      INFO("table " << k->name << ", case " << t);
      REQUIRE(std::memcmp(Zt.data(), ref.data(), sizeof(double) * 54) == 0);
    }
  }
}

TEST_CASE("cholesky_solve_upper's four-column back substitution has the bits of the one-column loop", "[solver]") {
  std::mt19937_64 rng(23);
  std::normal_distribution<double> N(0.0, 1.0);
  for (int n = 1; n <= 23; ++n) {
    const int ld = n + 3;
    std::vector<double> A(static_cast<std::size_t>(ld) * n, 0.0), work(n);
    // A = B^T B + n I (upper triangle, column-major), factorised in place.
    std::vector<double> Bm(static_cast<std::size_t>(n) * n);
    for (double& v : Bm) v = N(rng);
    for (int j = 0; j < n; ++j)
      for (int i = 0; i <= j; ++i) {
        double s = i == j ? n : 0.0;
        for (int k = 0; k < n; ++k) s += Bm[static_cast<std::size_t>(k * n + i)] * Bm[static_cast<std::size_t>(k * n + j)];
        A[static_cast<std::size_t>(j) * ld + i] = s;
      }
    REQUIRE(objslam::dense::cholesky_upper(A.data(), n, ld, work.data()));
    std::vector<double> b(n);
    for (double& v : b) v = N(rng);
    std::vector<double> x = b, ref = b;
    objslam::dense::cholesky_solve_upper(A.data(), n, ld, x.data());
    // The former loops: forward as in cholesky_solve_upper, backward one column at a time.
    for (int i = 0; i < n; ++i) {
      const double* ci = A.data() + static_cast<std::ptrdiff_t>(i) * ld;
      const double s = ref[i] - (i > 0 ? Eigen::Map<const Eigen::VectorXd>(ci, i).dot(
                                              Eigen::Map<const Eigen::VectorXd>(ref.data(), i))
                                        : 0.0);
      ref[i] = s / ci[i];
    }
    for (int i = n - 1; i >= 0; --i) {
      const double* ci = A.data() + static_cast<std::ptrdiff_t>(i) * ld;
      const double xi = ref[i] / ci[i];
      ref[i] = xi;
      for (int k = 0; k < i; ++k) ref[k] -= ci[k] * xi;
    }
    INFO("n = " << n);
    REQUIRE(std::memcmp(x.data(), ref.data(), sizeof(double) * n) == 0);
  }
}

TEST_CASE("box_products kernels have the bits of Eigen's Jacobian products", "[solver]") {
  // The solver's box terms once formed these five products with Eigen; the
  // kernels must reproduce them to the bit (results unchanged), on either table.
  using J46 = Eigen::Matrix<double, 4, 6>;
  using J49 = Eigen::Matrix<double, 4, 9>;
  std::mt19937_64 rng(11);
  std::normal_distribution<double> N(0.0, 1.0);
  const objslam::dense::Kernels* tables[2] = {&objslam::dense::portable_kernels(), objslam::dense::avx2_kernels()};
  for (int t = 0; t < 2000; ++t) {
    J46 Jx;
    J49 Jq;
    Eigen::Vector4d r;
    for (int i = 0; i < 24; ++i) Jx.data()[i] = N(rng) * std::exp(3.0 * N(rng));
    for (int i = 0; i < 36; ++i) Jq.data()[i] = N(rng) * std::exp(3.0 * N(rng));
    for (int i = 0; i < 4; ++i) r(i) = N(rng);
    if (t % 4 == 0) {  // a masked box side: a zero row
      Jx.row(t % 3).setZero();
      Jq.row(t % 3).setZero();
      r(t % 3) = 0.0;
    }
    const Eigen::Matrix<double, 6, 6> xx = Jx.transpose() * Jx;
    const Eigen::Matrix<double, 6, 1> xr = Jx.transpose() * r;
    const Eigen::Matrix<double, 6, 9> xq = Jx.transpose() * Jq;
    const Eigen::Matrix<double, 9, 9> qq = Jq.transpose().lazyProduct(Jq);
    const Eigen::Matrix<double, 9, 1> qr = Jq.transpose() * r;
    for (const objslam::dense::Kernels* k : tables) {
      if (!k) continue;
      Eigen::Matrix<double, 6, 6> a;
      Eigen::Matrix<double, 6, 1> b;
      Eigen::Matrix<double, 6, 9> c;
      Eigen::Matrix<double, 9, 9> d;
      Eigen::Matrix<double, 9, 1> e;
      k->box_products(Jx.data(), Jq.data(), r.data(), a.data(), b.data(), c.data(), d.data(), e.data());
      INFO("table " << k->name << ", case " << t);
      REQUIRE(std::memcmp(a.data(), xx.data(), sizeof(double) * 36) == 0);
      REQUIRE(std::memcmp(b.data(), xr.data(), sizeof(double) * 6) == 0);
      REQUIRE(std::memcmp(c.data(), xq.data(), sizeof(double) * 54) == 0);
      REQUIRE(std::memcmp(d.data(), qq.data(), sizeof(double) * 81) == 0);
      REQUIRE(std::memcmp(e.data(), qr.data(), sizeof(double) * 9) == 0);
    }
  }
}
