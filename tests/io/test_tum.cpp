// TUM text formats: malformed-line classes and associate.py semantics.
#include <catch2/catch.hpp>

#include <Eigen/Geometry>
#include <algorithm>
#include <random>
#include <tuple>

#include "io_test_util.hpp"
#include "objslam/io/tum.hpp"

using namespace objslam;
using namespace objslam::io;
using objslam::test_io::has_diag;

TEST_CASE("TUM list: comments, fields and every malformed-line class") {
  const std::string text =
      "# color images\n"
      "1.000 rgb/1.png\n"
      "1.033 rgb/2.png extra\n"   // 3: wrong count
      "abc rgb/3.png\n"           // 4: bad timestamp
      "1.033 rgb/2.png\n"         // 5: ok
      "1.033 rgb/2b.png\n"        // 6: duplicate
      "1.010 rgb/0.png\n"         // 7: out of order
      "\n"
      "1.066,rgb/4.png\n";        // 9: comma separated is accepted
  Diagnostics d;
  std::vector<TimedPath> v;
  REQUIRE(parse_tum_list(text, "rgb.txt", v, d));
  REQUIRE(v.size() == 3);
  REQUIRE(v[0].t_ns == 1000000000LL);
  REQUIRE(v[1].path == "rgb/2.png");
  REQUIRE(v[1].line == 5);
  REQUIRE(v[2].path == "rgb/4.png");
  REQUIRE(has_diag(d, "rgb.txt:3: warning: expected 2 fields (timestamp path), got 3"));
  REQUIRE(has_diag(d, "rgb.txt:4: warning: timestamp 'abc' is not a valid time"));
  REQUIRE(has_diag(d, "rgb.txt:6: warning: duplicated timestamp 1.033 (first at line 5)"));
  REQUIRE(has_diag(d, "rgb.txt:7: warning: timestamp 1.010 out of order"));
  REQUIRE(d.warnings() == 4);
  REQUIRE(d.errors() == 0);
}

TEST_CASE("TUM trajectory: poses, NaN/Inf, non-numeric, zero quaternion") {
  const std::string text =
      "# timestamp tx ty tz qx qy qz qw\n"
      "1.0 1 2 3 0 0 0 1\n"
      "2.0 1 2 nan 0 0 0 1\n"
      "3.0 1 2 3 0 0 0 inf\n"
      "4.0 1 2 3 0 0 0 x\n"
      "5.0 1 2 3 0 0 0 0\n"
      "6.0 0 0 0 0 0 0.7071068 0.7071068\n"
      "7.0 0 0 0 0 0 0\n";
  Diagnostics d;
  std::vector<TimedPose> v;
  REQUIRE(parse_tum_trajectory(text, "gt.txt", v, d));
  REQUIRE(v.size() == 2);
  REQUIRE(v[0].pose.t == Vec3(1, 2, 3));
  REQUIRE((v[0].pose.R - Mat3::Identity()).norm() < 1e-15);
  // 90 degrees about z
  REQUIRE((v[1].pose.R * Vec3::UnitX() - Vec3::UnitY()).norm() < 1e-6);
  REQUIRE(has_diag(d, "gt.txt:3: warning: field 4: 'nan' is not a finite number"));
  REQUIRE(has_diag(d, "gt.txt:4: warning: field 8: 'inf' is not a finite number"));
  REQUIRE(has_diag(d, "gt.txt:5: warning: field 8: 'x' is not a finite number"));
  REQUIRE(has_diag(d, "gt.txt:6: warning: zero quaternion"));
  REQUIRE(has_diag(d, "gt.txt:8: warning: expected 8 fields"));
  REQUIRE(d.warnings() == 5);
}

TEST_CASE("TUM pose round trip keeps qw >= 0") {
  double f[7] = {0.5, -1, 2, -0.1, 0.2, 0.3, -0.9};
  Pose p;
  REQUIRE(pose_from_tum(f, p));
  double g[7];
  pose_to_tum(p, g);
  REQUIRE(g[6] >= 0);
  Pose q;
  REQUIRE(pose_from_tum(g, q));
  REQUIRE((p.R - q.R).norm() < 1e-12);
  REQUIRE((p.t - q.t).norm() == 0);
}

TEST_CASE("accelerometer.txt") {
  Diagnostics d;
  std::vector<TimedVec3> v;
  REQUIRE(parse_tum_vec3("1.0 0 -9.81 0\n2.0 0 -9.8\n", "acc.txt", v, d));
  REQUIRE(v.size() == 1);
  REQUIRE(v[0].v.y() == -9.81);
  REQUIRE(has_diag(d, "acc.txt:2: warning: expected 4 fields"));
}

TEST_CASE("read_tum_list reports a missing file as an error") {
  Diagnostics d;
  std::vector<TimedPath> v;
  REQUIRE_FALSE(read_tum_list("/nonexistent/rgb.txt", v, d));
  REQUIRE(has_diag(d, "/nonexistent/rgb.txt: error: cannot open"));
}

namespace {
// Direct transcription of TUM's associate.py (all pairs, sort, greedy) as
// the reference the fast implementation must reproduce.
std::vector<std::pair<std::size_t, std::size_t>> reference_associate(const std::vector<std::int64_t>& a,
                                                                     const std::vector<std::int64_t>& b,
                                                                     std::int64_t max_diff, std::int64_t offset) {
  std::vector<std::tuple<std::int64_t, std::int64_t, std::int64_t, std::size_t, std::size_t>> pm;
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = 0; j < b.size(); ++j) {
      const std::int64_t d = a[i] - (b[j] + offset);
      const std::int64_t ad = d < 0 ? -d : d;
      if (ad < max_diff) pm.emplace_back(ad, a[i], b[j], i, j);
    }
  std::sort(pm.begin(), pm.end());
  std::vector<char> ua(a.size()), ub(b.size());
  std::vector<std::pair<std::size_t, std::size_t>> m;
  for (const auto& p : pm) {
    auto i = std::get<3>(p), j = std::get<4>(p);
    if (ua[i] || ub[j]) continue;
    ua[i] = ub[j] = 1;
    m.emplace_back(i, j);
  }
  std::sort(m.begin(), m.end());
  return m;
}
}  // namespace

TEST_CASE("associate: one-to-one, greedy by smallest difference, strict bound") {
  const std::int64_t ms = 1000000;
  // b[0] is 5 ms from a[0] and 3 ms from a[1]: greedy gives b0->a1, then a0
  // takes b1 (15 ms). b2 is exactly 20 ms away from a2: not < 0.02 s.
  std::vector<std::int64_t> a = {100 * ms, 108 * ms, 200 * ms};
  std::vector<std::int64_t> b = {105 * ms, 85 * ms, 180 * ms};
  auto m = associate(a, b, 20 * ms);
  REQUIRE(m.size() == 2);
  REQUIRE(m[0] == std::make_pair<std::size_t, std::size_t>(0, 1));
  REQUIRE(m[1] == std::make_pair<std::size_t, std::size_t>(1, 0));
  // with a 1 ns larger bound a2-b2 matches
  REQUIRE(associate(a, b, 20 * ms + 1).size() == 3);
  // offset shifts b
  auto mo = associate(a, b, 20 * ms, 15 * ms);  // b + 15 ms = {120, 100, 195}
  REQUIRE(mo.size() == 3);
  REQUIRE(mo[0].second == 1);
}

TEST_CASE("associate matches the associate.py reference on random streams") {
  std::mt19937 rng(12345);
  for (int trial = 0; trial < 50; ++trial) {
    std::uniform_int_distribution<int> na(0, 60), step(1, 40);
    std::vector<std::int64_t> a, b;
    std::int64_t t = 0;
    for (int k = na(rng); k > 0; --k) a.push_back(t += step(rng) * 1000000LL);
    t = 0;
    for (int k = na(rng); k > 0; --k) b.push_back(t += step(rng) * 1000000LL);
    if (trial % 5 == 0) std::shuffle(b.begin(), b.end(), rng);  // unsorted input
    INFO("trial " << trial);
    REQUIRE(associate(a, b, 20000000, 0) == reference_associate(a, b, 20000000, 0));
    REQUIRE(associate(a, b, 7000000, 3000000) == reference_associate(a, b, 7000000, 3000000));
  }
}

TEST_CASE("nearest_index: nearest within the bound, ties to the earlier") {
  std::vector<std::int64_t> t = {10, 20, 30};
  REQUIRE(nearest_index(t, 14, 5) == 0);
  REQUIRE(nearest_index(t, 15, 5) == 0);
  REQUIRE(nearest_index(t, 16, 5) == 1);
  REQUIRE(nearest_index(t, 36, 5) == -1);
  REQUIRE(nearest_index(t, 35, 5) == 2);
  REQUIRE(nearest_index(t, 4, 5) == -1);
  REQUIRE(nearest_index({}, 4, 5) == -1);
}
