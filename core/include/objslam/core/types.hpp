#pragma once
// Plain data the core consumes. The core never sees an OpenCV or libcamera
// type: images arrive as views (pointer, stride, size) owned by the caller.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <cstring>

#include "objslam/core/capacity.hpp"

namespace objslam {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Vec4 = Eigen::Vector4d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Vec9 = Eigen::Matrix<double, 9, 1>;
using Mat3 = Eigen::Matrix3d;
using Mat4 = Eigen::Matrix4d;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Mat9 = Eigen::Matrix<double, 9, 9>;

/// Pinhole intrinsics and the image size they belong to.
struct Intrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  int width = 0, height = 0;
  Mat3 K() const {
    Mat3 k;
    k << fx, 0, cx, 0, fy, cy, 0, 0, 1;
    return k;
  }
};

/// Axis-aligned image box (xmin, ymin, xmax, ymax) in pixels.
using Box = Eigen::Vector4d;

/// A fixed-size, zero-terminated label.
struct Label {
  std::array<char, cap::kLabelBytes> s{};
  Label() = default;
  explicit Label(const char* c) { set(c); }
  void set(const char* c) {
    std::size_t n = 0;
    for (; c && c[n] && n + 1 < s.size(); ++n) s[n] = c[n];
    for (std::size_t k = n; k < s.size(); ++k) s[k] = 0;
  }
  const char* c_str() const { return s.data(); }
  bool operator==(const Label& o) const { return std::strcmp(s.data(), o.s.data()) == 0; }
  bool operator!=(const Label& o) const { return !(*this == o); }
  bool empty() const { return s[0] == 0; }
};

/// One 2-D detection of a frame.
struct Detection {
  Box box = Box::Zero();
  Label label;
  double score = 0;
  /// Ground-truth identity when the dataset has one (oracle association
  /// only); -1 otherwise. Never read by the default pipeline.
  std::int32_t instance = -1;
};

/// A depth image view: either metres (float) or raw units (uint16 + scale).
struct DepthView {
  enum class Kind : std::uint8_t { kNone, kMetresF32, kRawU16 };
  Kind kind = Kind::kNone;
  const void* data = nullptr;
  int width = 0, height = 0;
  std::size_t stride_bytes = 0;   ///< bytes between rows
  double metres_per_unit = 0;     ///< kRawU16: metres = raw * metres_per_unit
  bool valid() const { return kind != Kind::kNone && data != nullptr && width > 0 && height > 0; }
  /// Depth in metres at (u, v); 0 for invalid/missing (NaN, 0 raw).
  double at(int u, int v) const {
    if (u < 0 || v < 0 || u >= width || v >= height) return 0.0;
    const auto* row = static_cast<const std::uint8_t*>(data) + static_cast<std::size_t>(v) * stride_bytes;
    if (kind == Kind::kMetresF32) {
      float f;
      std::memcpy(&f, row + static_cast<std::size_t>(u) * sizeof(float), sizeof f);
      return (f > 0.0f && f < 1e4f) ? static_cast<double>(f) : 0.0;  // rejects NaN too
    }
    if (kind == Kind::kRawU16) {
      std::uint16_t r;
      std::memcpy(&r, row + static_cast<std::size_t>(u) * sizeof r, sizeof r);
      return r == 0 ? 0.0 : static_cast<double>(r) * metres_per_unit;
    }
    return 0.0;
  }
};

}  // namespace objslam
