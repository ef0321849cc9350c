#pragma once
// StaticVector<T, N>: a vector with a compile-time capacity and no heap.
// push_back on a full vector returns false (the caller counts the refusal);
// it never allocates and never aborts.
#include <array>
#include <cstddef>
#include <utility>

namespace objslam {

template <typename T, std::size_t N>
class StaticVector {
 public:
  using value_type = T;
  static constexpr std::size_t kCapacity = N;

  constexpr std::size_t size() const { return size_; }
  constexpr std::size_t capacity() const { return N; }
  constexpr bool empty() const { return size_ == 0; }
  constexpr bool full() const { return size_ == N; }
  void clear() { size_ = 0; }

  bool push_back(const T& v) {
    if (size_ == N) return false;
    data_[size_++] = v;
    return true;
  }
  /// Default-constructs a new element at the back; nullptr when full.
  T* emplace_back() {
    if (size_ == N) return nullptr;
    data_[size_] = T{};
    return &data_[size_++];
  }
  void pop_back() {
    if (size_ > 0) --size_;
  }
  /// Removes element i keeping the order of the others (deterministic).
  void erase(std::size_t i) {
    if (i >= size_) return;
    for (std::size_t k = i + 1; k < size_; ++k) data_[k - 1] = std::move(data_[k]);
    --size_;
  }
  /// Shrinks to n (n <= size()).
  void resize_down(std::size_t n) {
    if (n < size_) size_ = n;
  }

  T& operator[](std::size_t i) { return data_[i]; }
  const T& operator[](std::size_t i) const { return data_[i]; }
  T& back() { return data_[size_ - 1]; }
  const T& back() const { return data_[size_ - 1]; }
  T* begin() { return data_.data(); }
  T* end() { return data_.data() + size_; }
  const T* begin() const { return data_.data(); }
  const T* end() const { return data_.data() + size_; }
  T* data() { return data_.data(); }
  const T* data() const { return data_.data(); }

 private:
  std::array<T, N> data_{};
  std::size_t size_ = 0;
};

}  // namespace objslam
