#pragma once
// FrameQueue<T, N>: a fixed-size single-producer / single-consumer ring.
//
// Used by the libcamera backend: the completion slot (libcamera's thread) is
// the only producer, Camera::read (the pipeline thread) the only consumer.
// Lock-free: the producer writes only `tail_`, the consumer only `head_`, each
// publishes with release and observes the other with acquire. try_push and
// try_pop never block and never allocate: the N slots are members, constructed
// once with the queue. A full queue refuses the item (the caller counts it);
// an empty one returns false.
#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>

namespace objslam::hal {

template <typename T, std::size_t N>
class FrameQueue {
  static_assert(N >= 1, "FrameQueue needs at least one slot");

 public:
  static constexpr std::size_t kCapacity = N;

  FrameQueue() = default;
  FrameQueue(const FrameQueue&) = delete;
  FrameQueue& operator=(const FrameQueue&) = delete;

  /// Producer side. False (item not stored, `refused()` incremented) when full.
  bool try_push(const T& item) {
    const std::uint64_t tail = tail_.load(std::memory_order_relaxed);
    const std::uint64_t head = head_.load(std::memory_order_acquire);
    if (tail - head >= N) {
      refused_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    slots_[static_cast<std::size_t>(tail % N)] = item;
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

  /// Consumer side. False when empty (`out` untouched).
  bool try_pop(T& out) {
    const std::uint64_t head = head_.load(std::memory_order_relaxed);
    const std::uint64_t tail = tail_.load(std::memory_order_acquire);
    if (head == tail) return false;
    out = slots_[static_cast<std::size_t>(head % N)];
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  /// Approximate when called concurrently; exact from either side alone.
  std::size_t size() const {
    const std::uint64_t tail = tail_.load(std::memory_order_acquire);
    const std::uint64_t head = head_.load(std::memory_order_acquire);
    return static_cast<std::size_t>(tail - head);
  }
  bool empty() const { return size() == 0; }
  bool full() const { return size() >= N; }
  constexpr std::size_t capacity() const { return N; }
  /// Items refused because the queue was full (producer side counter).
  std::uint64_t refused() const { return refused_.load(std::memory_order_relaxed); }

 private:
  std::array<T, N> slots_{};
  // Separate cache lines so producer and consumer do not false-share.
  alignas(64) std::atomic<std::uint64_t> head_{0};
  alignas(64) std::atomic<std::uint64_t> tail_{0};
  alignas(64) std::atomic<std::uint64_t> refused_{0};
};

}  // namespace objslam::hal
