// Drop detection from sequence-number and timestamp gaps.
#include <catch2/catch.hpp>

#include "objslam/hal/drop_detector.hpp"

using objslam::hal::CameraStats;
using objslam::hal::DropDetector;

TEST_CASE("drop detector: a clean stream has no drops") {
  DropDetector d;
  d.configure(33'333'333);
  for (std::uint64_t i = 0; i < 100; ++i)
    d.observe(i, 1'000'000'000 + static_cast<std::int64_t>(i) * 33'333'333 + (i % 2 ? 2'000'000 : 0));
  REQUIRE(d.delivered() == 100);
  REQUIRE(d.dropped_sequence() == 0);
  REQUIRE(d.dropped_timestamp() == 0);
  REQUIRE(d.out_of_order() == 0);
}

TEST_CASE("drop detector: sequence gaps count the missing frames") {
  DropDetector d;
  d.configure(10'000'000);
  const std::uint64_t seqs[] = {5, 6, 9, 10, 20};
  std::int64_t t = 0;
  for (auto s : seqs) {
    d.observe(s, t);
    t += 10'000'000;  // timestamps regular: only the sequence shows the loss
  }
  REQUIRE(d.dropped_sequence() == 2 + 9);
  REQUIRE(d.dropped_timestamp() == 0);
  CameraStats st;
  d.fill(st);
  REQUIRE(st.delivered == 5);
  REQUIRE(st.dropped_sequence == 11);
}

TEST_CASE("drop detector: timestamp gaps count the missing periods") {
  DropDetector d;
  d.configure(10'000'000);
  // Sequence contiguous (e.g. request counter), but 2 periods missing, then 4.
  const std::int64_t ts[] = {0, 10'000'000, 40'000'000, 50'000'000, 100'000'000, 114'000'000};
  std::uint64_t s = 0;
  for (auto t : ts) d.observe(s++, t);
  // 10->40 ms: 3 periods, 2 lost; 50->100: 5 periods, 4 lost; 100->114: 1.4 < 1.5, none.
  REQUIRE(d.dropped_timestamp() == 2 + 4);
  REQUIRE(d.dropped_sequence() == 0);
}

TEST_CASE("drop detector: learns the period as the smallest interval") {
  DropDetector d;
  d.configure(0);
  std::int64_t t = 0;
  std::uint64_t s = 0;
  d.observe(s++, t);
  for (int i = 0; i < 5; ++i) d.observe(s++, t += 20'000'000);
  REQUIRE(d.period_ns() == 20'000'000);
  d.observe(s++, t += 60'000'000);  // 3 periods: 2 lost
  REQUIRE(d.dropped_timestamp() == 2);
}

TEST_CASE("drop detector: non-increasing frames and stream reset") {
  DropDetector d;
  d.configure(10);
  d.observe(1, 100);
  d.observe(1, 100);  // duplicate
  REQUIRE(d.out_of_order() == 1);
  REQUIRE(d.dropped_sequence() == 0);
  d.reset_stream();
  d.observe(1000, 5000);  // after a restart: neither counts as a drop
  REQUIRE(d.dropped_sequence() == 0);
  REQUIRE(d.dropped_timestamp() == 0);
  d.observe(1002, 5020);
  REQUIRE(d.dropped_sequence() == 1);
  REQUIRE(d.dropped_timestamp() == 1);
}
