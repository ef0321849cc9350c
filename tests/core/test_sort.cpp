// SORT tracker: identities kept through noise and missed detections, births,
// deaths after max age.
#include <catch2/catch.hpp>

#include <map>
#include <memory>
#include <random>

#include "objslam/core/frontend/sort.hpp"

using namespace objslam;

TEST_CASE("sort keeps identities of moving boxes with missed detections") {
  auto trk = std::make_unique<SortTracker>();
  FrontendParams p;
  std::mt19937 rng(42);
  std::normal_distribution<double> g(0, 1.0);
  std::uniform_real_distribution<double> u01(0, 1);
  // Three boxes with constant velocities (px/frame).
  const double x0[3] = {50, 300, 500}, y0[3] = {100, 200, 120}, vx[3] = {4, -2, 0.5}, vy[3] = {0.5, 1, -1};
  const double w[3] = {60, 80, 50}, h[3] = {90, 60, 50};
  std::map<int, int> obj_track;  // object -> first track id
  int switches = 0, matched = 0, missed = 0;
  for (int f = 0; f < 60; ++f) {
    Box boxes[3];
    Label labels[3];
    bool valid[3];
    int obj[3];
    std::size_t n = 0;
    for (int o = 0; o < 3; ++o) {
      if (u01(rng) < 0.15 && f > 2 && f < 55) {
        ++missed;
        continue;
      }
      const double cx = x0[o] + vx[o] * f + g(rng), cy = y0[o] + vy[o] * f + g(rng);
      boxes[n] = Box(cx - 0.5 * w[o], cy - 0.5 * h[o], cx + 0.5 * w[o], cy + 0.5 * h[o]);
      labels[n].set("thing");
      valid[n] = true;
      obj[n] = o;
      ++n;
    }
    std::int32_t dt[3];
    trk->step(boxes, labels, valid, n, p, dt);
    for (std::size_t i = 0; i < n; ++i) {
      REQUIRE(dt[i] >= 0);
      const int id = trk->tracks()[static_cast<std::size_t>(dt[i])].id;
      auto it = obj_track.find(obj[i]);
      if (it == obj_track.end()) obj_track[obj[i]] = id;
      else if (it->second != id) {
        ++switches;
        it->second = id;
      }
      ++matched;
    }
  }
  REQUIRE(missed > 5);
  REQUIRE(switches == 0);
  REQUIRE(trk->tracks().size() == 3);
  REQUIRE(trk->counters().born == 3);
  for (const Track& t : trk->tracks()) REQUIRE(t.hits >= 40);

  // No detections: every track dies after max_age frames.
  StaticVector<std::int32_t, cap::kMaxTracks> died;
  std::size_t total_died = 0;
  for (int f = 0; f <= p.sort_max_age; ++f) {
    trk->step(nullptr, nullptr, nullptr, 0, p, nullptr, &died);
    total_died += died.size();
    if (f < p.sort_max_age) REQUIRE(trk->tracks().size() == 3);
  }
  REQUIRE(trk->tracks().empty());
  REQUIRE(total_died == 3);
  REQUIRE(trk->counters().died == 3);
}

TEST_CASE("sort gates by IoU and respects invalid detections") {
  auto trk = std::make_unique<SortTracker>();
  FrontendParams p;
  Box b[2] = {Box(100, 100, 150, 150), Box(400, 100, 450, 150)};
  bool valid[2] = {true, false};
  std::int32_t dt[2];
  trk->step(b, nullptr, valid, 2, p, dt);
  REQUIRE(dt[0] == 0);
  REQUIRE(dt[1] == -1);
  REQUIRE(trk->tracks().size() == 1);
  // A far-away box does not match: a second track is born.
  b[0] = Box(300, 300, 350, 350);
  trk->step(b, nullptr, valid, 1, p, dt);
  REQUIRE(trk->tracks().size() == 2);
  REQUIRE(trk->tracks()[static_cast<std::size_t>(dt[0])].id == 1);
  REQUIRE(trk->tracks()[static_cast<std::size_t>(dt[0])].hits == 1);
}
