#include "objslam/hal/pixel_convert.hpp"

namespace objslam::hal {
namespace {

inline std::uint8_t clamp8(int v) {
  return static_cast<std::uint8_t>(v < 0 ? 0 : (v > 255 ? 255 : v));
}

// BT.601 in 16.16 fixed point. Right shifts of negative ints are arithmetic
// on every compiler we use (and defined so by C++20).
inline void yuv_to_rgb(int y, int u, int v, YuvRange range, std::uint8_t* out) {
  const int d = u - 128;
  const int e = v - 128;
  int c, r, g, b;
  if (range == YuvRange::kFull) {
    c = y << 16;
    r = c + 91881 * e;
    g = c - 22554 * d - 46802 * e;
    b = c + 116130 * d;
  } else {
    c = 76309 * (y - 16);
    r = c + 104597 * e;
    g = c - 25675 * d - 53279 * e;
    b = c + 132201 * d;
  }
  out[0] = clamp8((r + 32768) >> 16);
  out[1] = clamp8((g + 32768) >> 16);
  out[2] = clamp8((b + 32768) >> 16);
}

bool plane_ok(const ImagePlane& p, std::size_t row_bytes, int rows) {
  if (!p.data || rows <= 0 || p.stride < row_bytes) return false;
  // The last row needs only row_bytes, not a full stride.
  const std::size_t need = p.stride * static_cast<std::size_t>(rows - 1) + row_bytes;
  return p.length >= need;
}

}  // namespace

const char* to_string(PixelFormat f) {
  switch (f) {
    case PixelFormat::kRGB888: return "RGB888";
    case PixelFormat::kBGR888: return "BGR888";
    case PixelFormat::kXRGB8888: return "XRGB8888";
    case PixelFormat::kXBGR8888: return "XBGR8888";
    case PixelFormat::kYUYV: return "YUYV";
    case PixelFormat::kNV12: return "NV12";
  }
  return "unknown";
}

int plane_count(PixelFormat f) { return f == PixelFormat::kNV12 ? 2 : 1; }

std::size_t min_stride(PixelFormat f, int width, int plane) {
  if (width <= 0) return 0;
  const auto w = static_cast<std::size_t>(width);
  switch (f) {
    case PixelFormat::kRGB888:
    case PixelFormat::kBGR888: return plane == 0 ? 3 * w : 0;
    case PixelFormat::kXRGB8888:
    case PixelFormat::kXBGR8888: return plane == 0 ? 4 * w : 0;
    case PixelFormat::kYUYV: return plane == 0 ? 2 * w : 0;
    case PixelFormat::kNV12: return plane <= 1 ? w : 0;  // Y row, or UV pairs: w/2 * 2
  }
  return 0;
}

Status convert_to_rgb8(const SourceImage& src, std::uint8_t* dst, std::size_t dst_stride,
                       std::size_t dst_capacity) {
  const int w = src.width, h = src.height;
  if (!dst || w <= 0 || h <= 0) return Status::kInvalidInput;
  const auto uw = static_cast<std::size_t>(w);
  const auto uh = static_cast<std::size_t>(h);
  if (dst_stride < 3 * uw || dst_capacity < dst_stride * (uh - 1) + 3 * uw) return Status::kInvalidInput;
  const bool yuv = src.format == PixelFormat::kYUYV || src.format == PixelFormat::kNV12;
  if (yuv && (w % 2) != 0) return Status::kInvalidInput;
  if (src.format == PixelFormat::kNV12 && (h % 2) != 0) return Status::kInvalidInput;
  if (!plane_ok(src.planes[0], min_stride(src.format, w, 0), h)) return Status::kInvalidInput;
  if (src.format == PixelFormat::kNV12 && !plane_ok(src.planes[1], min_stride(src.format, w, 1), h / 2))
    return Status::kInvalidInput;

  const ImagePlane& p0 = src.planes[0];
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* s = p0.data + p0.stride * static_cast<std::size_t>(y);
    std::uint8_t* o = dst + dst_stride * static_cast<std::size_t>(y);
    switch (src.format) {
      case PixelFormat::kRGB888:  // memory B, G, R
        for (int x = 0; x < w; ++x, s += 3, o += 3) { o[0] = s[2]; o[1] = s[1]; o[2] = s[0]; }
        break;
      case PixelFormat::kBGR888:  // memory R, G, B
        for (int x = 0; x < w; ++x, s += 3, o += 3) { o[0] = s[0]; o[1] = s[1]; o[2] = s[2]; }
        break;
      case PixelFormat::kXRGB8888:  // memory B, G, R, X
        for (int x = 0; x < w; ++x, s += 4, o += 3) { o[0] = s[2]; o[1] = s[1]; o[2] = s[0]; }
        break;
      case PixelFormat::kXBGR8888:  // memory R, G, B, X
        for (int x = 0; x < w; ++x, s += 4, o += 3) { o[0] = s[0]; o[1] = s[1]; o[2] = s[2]; }
        break;
      case PixelFormat::kYUYV:  // Y0 U Y1 V
        for (int x = 0; x < w; x += 2, s += 4, o += 6) {
          yuv_to_rgb(s[0], s[1], s[3], src.range, o);
          yuv_to_rgb(s[2], s[1], s[3], src.range, o + 3);
        }
        break;
      case PixelFormat::kNV12: {
        const ImagePlane& p1 = src.planes[1];
        const std::uint8_t* uv = p1.data + p1.stride * static_cast<std::size_t>(y / 2);
        for (int x = 0; x < w; ++x, o += 3) {
          const std::size_t c = static_cast<std::size_t>(x / 2) * 2;
          yuv_to_rgb(s[x], uv[c], uv[c + 1], src.range, o);
        }
        break;
      }
    }
  }
  return Status::kOk;
}

}  // namespace objslam::hal
