// FrameQueue: full / empty / wrap-around, FIFO order, refusal counting, no
// allocation on push/pop, and a two-thread producer/consumer run.
#include <catch2/catch.hpp>

#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <new>
#include <thread>

#include "objslam/hal/frame_queue.hpp"

namespace {
std::atomic<long> g_allocs{0};
}
void* operator new(std::size_t n) {
  g_allocs.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

using objslam::hal::FrameQueue;

struct Item {
  std::uint64_t seq = 0;
  std::int64_t t_ns = 0;
  int payload[8] = {};
};

TEST_CASE("frame queue: empty, fill to capacity, refuse when full") {
  FrameQueue<Item, 4> q;
  Item it;
  REQUIRE(q.empty());
  REQUIRE_FALSE(q.try_pop(it));
  for (std::uint64_t i = 0; i < 4; ++i) {
    Item in;
    in.seq = i;
    REQUIRE(q.try_push(in));
  }
  REQUIRE(q.full());
  REQUIRE(q.size() == 4);
  Item extra;
  extra.seq = 99;
  REQUIRE_FALSE(q.try_push(extra));
  REQUIRE_FALSE(q.try_push(extra));
  REQUIRE(q.refused() == 2);
  for (std::uint64_t i = 0; i < 4; ++i) {
    REQUIRE(q.try_pop(it));
    REQUIRE(it.seq == i);  // FIFO, the refused item never appears
  }
  it.seq = 12345;
  REQUIRE_FALSE(q.try_pop(it));
  REQUIRE(it.seq == 12345);  // untouched on empty
}

TEST_CASE("frame queue: wraps around many times keeping order") {
  FrameQueue<Item, 3> q;
  std::uint64_t next_in = 0, next_out = 0;
  // Interleave pushes and pops with a varying fill level.
  for (int round = 0; round < 1000; ++round) {
    const int pushes = 1 + round % 3;
    for (int k = 0; k < pushes; ++k) {
      Item in;
      in.seq = next_in;
      in.payload[7] = static_cast<int>(next_in * 3);
      if (q.try_push(in)) ++next_in;
    }
    const int pops = 1 + (round * 7) % 3;
    for (int k = 0; k < pops; ++k) {
      Item out;
      if (q.try_pop(out)) {
        REQUIRE(out.seq == next_out);
        REQUIRE(out.payload[7] == static_cast<int>(next_out * 3));
        ++next_out;
      }
    }
    REQUIRE(q.size() == next_in - next_out);
    REQUIRE(q.size() <= 3);
  }
  REQUIRE(next_in > 1000);  // wrapped the 3 slots hundreds of times
}

TEST_CASE("frame queue: push and pop never allocate") {
  FrameQueue<Item, 8> q;
  const long before = g_allocs.load();
  Item it;
  for (int i = 0; i < 10000; ++i) {
    it.seq = static_cast<std::uint64_t>(i);
    (void)q.try_push(it);
    if (i % 3 == 0) (void)q.try_pop(it);
  }
  while (q.try_pop(it)) {
  }
  const long after = g_allocs.load();
  REQUIRE(after == before);
  // The counter works (so the check above can fail).
  auto* p = new int(3);
  REQUIRE(g_allocs.load() == after + 1);
  delete p;
}

TEST_CASE("frame queue: one producer thread, one consumer thread") {
  static FrameQueue<Item, 4> q;
  constexpr std::uint64_t kN = 20000;
  std::atomic<bool> done{false};
  std::uint64_t pushed = 0;
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kN; ++i) {
      Item in;
      in.seq = i;
      in.t_ns = static_cast<std::int64_t>(i) * 10;
      if (q.try_push(in)) ++pushed;
    }
    done.store(true);
  });
  std::uint64_t received = 0, last = 0;
  bool ordered = true, consistent = true;
  Item out;
  while (!done.load() || !q.empty()) {
    if (q.try_pop(out)) {
      if (received > 0 && out.seq <= last) ordered = false;
      if (out.t_ns != static_cast<std::int64_t>(out.seq) * 10) consistent = false;
      last = out.seq;
      ++received;
    }
  }
  producer.join();
  while (q.try_pop(out)) ++received;
  REQUIRE(ordered);
  REQUIRE(consistent);
  REQUIRE(received == pushed);
  REQUIRE(pushed + q.refused() == kN);
}
