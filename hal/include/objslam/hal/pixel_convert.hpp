#pragma once
// Stride-aware conversion of camera pixel formats to packed RGB8 (R, G, B
// bytes per pixel) in a caller-owned buffer. No allocation.
//
// Format names follow libcamera / DRM fourcc semantics, where the name lists
// components from the most significant bit of a little-endian word, so the
// BYTE order in memory is reversed:
//   kRGB888   (DRM 'RG24')  memory: B, G, R
//   kBGR888   (DRM 'BG24')  memory: R, G, B
//   kXRGB8888 (DRM 'XR24')  memory: B, G, R, X
//   kXBGR8888 (DRM 'XB24')  memory: R, G, B, X
//   kYUYV     packed 4:2:2  memory: Y0, U, Y1, V
//   kNV12     planar 4:2:0  plane 0: Y (width x height), plane 1: interleaved
//                            U, V (width/2 x height/2 pairs)
// Every source plane has its own stride (bytes between rows, >= the packed
// row) so padded buffers from V4L2/DMA heaps convert correctly.
// YUV: BT.601 matrix, full range (sYCC/JPEG, libcamera's default for
// viewfinder streams) or limited range (16..235), integer arithmetic so
// every platform produces identical bytes.
#include <cstddef>
#include <cstdint>

#include "objslam/core/status.hpp"

namespace objslam::hal {

enum class PixelFormat : std::uint8_t { kRGB888, kBGR888, kXRGB8888, kXBGR8888, kYUYV, kNV12 };
enum class YuvRange : std::uint8_t { kFull, kLimited };

const char* to_string(PixelFormat f);

struct ImagePlane {
  const std::uint8_t* data = nullptr;
  std::size_t stride = 0;  ///< bytes between rows
  std::size_t length = 0;  ///< bytes available from data
};

struct SourceImage {
  PixelFormat format = PixelFormat::kRGB888;
  int width = 0, height = 0;
  ImagePlane planes[2];  ///< plane 1 used by kNV12 only
  YuvRange range = YuvRange::kFull;
};

/// Minimum packed bytes of one row of plane `plane` (0 if unused).
std::size_t min_stride(PixelFormat f, int width, int plane);
/// Number of planes the format uses (1 or 2).
int plane_count(PixelFormat f);

/// Converts src into dst (packed RGB8 rows of dst_stride >= 3*width bytes,
/// dst_capacity bytes in total). kInvalidInput on a null pointer, a size or
/// stride too small for the format, odd width for YUYV/NV12 or odd height for
/// NV12; dst untouched then.
Status convert_to_rgb8(const SourceImage& src, std::uint8_t* dst, std::size_t dst_stride,
                       std::size_t dst_capacity);

}  // namespace objslam::hal
