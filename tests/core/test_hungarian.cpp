// Hungarian (LSAP) against brute force on random matrices up to 8x8,
// rectangular, with forbidden entries, including all-forbidden.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <memory>
#include <random>
#include <vector>

#include "objslam/core/frontend/hungarian.hpp"

using objslam::Hungarian;

namespace {

struct Best {
  std::size_t count = 0;
  double total = 0;
  bool have = false;
};

// Exhaustive search over all partial matchings of allowed entries.
void brute(const Hungarian& h, Hungarian::Objective obj, Hungarian::Mode mode, std::size_t r,
           std::vector<bool>& used, std::size_t count, double total, Best* best) {
  if (r == h.rows()) {
    const double s = obj == Hungarian::Objective::kMaximise ? -1.0 : 1.0;
    bool better = false;
    if (!best->have) {
      better = true;
    } else if (mode == Hungarian::Mode::kMaxCardinality) {
      better = count > best->count || (count == best->count && s * total < s * best->total - 1e-12);
    } else {
      better = s * total < s * best->total - 1e-12;
    }
    if (better) {
      best->have = true;
      best->count = count;
      best->total = total;
    }
    return;
  }
  brute(h, obj, mode, r + 1, used, count, total, best);  // row r unassigned
  for (std::size_t c = 0; c < h.cols(); ++c) {
    if (used[c] || !h.allowed(r, c)) continue;
    used[c] = true;
    brute(h, obj, mode, r + 1, used, count + 1, total + h.value(r, c), best);
    used[c] = false;
  }
}

}  // namespace

TEST_CASE("hungarian matches brute force on random rectangular gated matrices") {
  auto h = std::make_unique<Hungarian>();
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> dim(1, 8);
  std::uniform_real_distribution<double> val(-5.0, 10.0);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  int trials = 0, all_forbidden = 0;
  for (int t = 0; t < 600; ++t) {
    const std::size_t rows = static_cast<std::size_t>(dim(rng));
    const std::size_t cols = static_cast<std::size_t>(t % 7 == 0 ? rows : static_cast<std::size_t>(dim(rng)));
    const double p_forbid = (t % 10 == 0) ? 1.0 : u01(rng) * 0.7;
    REQUIRE(h->reset(rows, cols) == objslam::Status::kOk);
    bool any = false;
    for (std::size_t r = 0; r < rows; ++r)
      for (std::size_t c = 0; c < cols; ++c)
        if (u01(rng) >= p_forbid) {
          // Some integer values to create ties.
          const double v = (t % 3 == 0) ? std::round(val(rng)) : val(rng);
          h->set(r, c, v);
          any = true;
        }
    if (!any) ++all_forbidden;
    for (int oi = 0; oi < 2; ++oi)
      for (int mi = 0; mi < 2; ++mi) {
        const auto obj = oi ? Hungarian::Objective::kMaximise : Hungarian::Objective::kMinimise;
        const auto mode = mi ? Hungarian::Mode::kPartial : Hungarian::Mode::kMaxCardinality;
        std::int32_t r2c[8];
        double total = 0;
        std::size_t pairs = 0;
        REQUIRE(h->solve(obj, mode, r2c, &total, &pairs) == objslam::Status::kOk);
        // A valid matching of allowed entries whose total is what was reported.
        std::vector<bool> cu(cols, false);
        double sum = 0;
        std::size_t cnt = 0;
        for (std::size_t r = 0; r < rows; ++r) {
          if (r2c[r] < 0) continue;
          const auto c = static_cast<std::size_t>(r2c[r]);
          REQUIRE(c < cols);
          REQUIRE_FALSE(cu[c]);
          cu[c] = true;
          REQUIRE(h->allowed(r, c));
          sum += h->value(r, c);
          ++cnt;
        }
        REQUIRE(cnt == pairs);
        REQUIRE(sum == Approx(total).margin(1e-9));
        Best best;
        std::vector<bool> used(cols, false);
        brute(*h, obj, mode, 0, used, 0, 0.0, &best);
        REQUIRE(best.have);
        REQUIRE(total == Approx(best.total).margin(1e-9));
        if (mode == Hungarian::Mode::kMaxCardinality) REQUIRE(cnt == best.count);
        if (!any) REQUIRE(cnt == 0);
        ++trials;
      }
  }
  REQUIRE(trials == 2400);
  REQUIRE(all_forbidden >= 50);
}

TEST_CASE("hungarian handles the full capacity and refuses larger problems") {
  auto h = std::make_unique<Hungarian>();
  const std::size_t n = Hungarian::kMaxSize;
  REQUIRE(h->reset(n + 1, 2) == objslam::Status::kCapacityExceeded);
  REQUIRE(h->reset(n, n) == objslam::Status::kOk);
  // Cost |r - c| + 1 except the anti-identity permutation gets 0: the optimum is that permutation.
  for (std::size_t r = 0; r < n; ++r)
    for (std::size_t c = 0; c < n; ++c)
      h->set(r, c, (r + c == n - 1) ? 0.0 : 1.0 + std::fabs(static_cast<double>(r) - static_cast<double>(c)));
  std::vector<std::int32_t> r2c(n);
  double total = -1;
  REQUIRE(h->solve(Hungarian::Objective::kMinimise, Hungarian::Mode::kMaxCardinality, r2c.data(), &total) ==
          objslam::Status::kOk);
  REQUIRE(total == 0.0);
  for (std::size_t r = 0; r < n; ++r) REQUIRE(r2c[r] == static_cast<std::int32_t>(n - 1 - r));
}

TEST_CASE("hungarian treats non-finite values as forbidden") {
  Hungarian* h = new Hungarian();
  REQUIRE(h->reset(2, 2) == objslam::Status::kOk);
  h->set(0, 0, std::nan(""));
  h->set(0, 1, 1.0);
  h->set(1, 0, 2.0);
  h->set(1, 1, INFINITY);
  std::int32_t r2c[2];
  double total = 0;
  REQUIRE(h->solve(Hungarian::Objective::kMaximise, Hungarian::Mode::kPartial, r2c, &total) == objslam::Status::kOk);
  REQUIRE(r2c[0] == 1);
  REQUIRE(r2c[1] == 0);
  REQUIRE(total == 3.0);
  delete h;
}
