// Pixel-format conversion to packed RGB8 on padded (strided) buffers, with
// the DRM byte order of libcamera's RGB888/BGR888 names checked explicitly.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <vector>

#include "objslam/hal/pixel_convert.hpp"

using namespace objslam::hal;
using objslam::Status;

namespace {

constexpr std::uint8_t kPad = 0xEE;

// A test colour per pixel that differs in every channel.
void colour(int x, int y, std::uint8_t rgb[3]) {
  rgb[0] = static_cast<std::uint8_t>(10 + 17 * x + 3 * y);
  rgb[1] = static_cast<std::uint8_t>(200 - 5 * x + 11 * y);
  rgb[2] = static_cast<std::uint8_t>(7 * x * y + 1);
}

// Independent floating-point BT.601 reference.
void ref_yuv(int y, int u, int v, bool full, double out[3]) {
  const double d = u - 128, e = v - 128;
  double c = y;
  double kr = 1.402, kgu = 0.344136, kgv = 0.714136, kb = 1.772;
  if (!full) {
    c = (y - 16) * 255.0 / 219.0;
    const double s = 255.0 / 224.0;
    kr *= s; kgu *= s; kgv *= s; kb *= s;
  }
  out[0] = std::min(255.0, std::max(0.0, c + kr * e));
  out[1] = std::min(255.0, std::max(0.0, c - kgu * d - kgv * e));
  out[2] = std::min(255.0, std::max(0.0, c + kb * d));
}

struct Dst {
  int w, h;
  std::size_t stride;
  std::vector<std::uint8_t> buf;
  Dst(int w_, int h_, std::size_t pad) : w(w_), h(h_), stride(3 * static_cast<std::size_t>(w_) + pad),
      buf(stride * static_cast<std::size_t>(h_), kPad) {}
  const std::uint8_t* px(int x, int y) const { return &buf[stride * static_cast<std::size_t>(y) + 3 * static_cast<std::size_t>(x)]; }
  bool padding_intact() const {
    for (int y = 0; y < h; ++y)
      for (std::size_t k = 3 * static_cast<std::size_t>(w); k < stride; ++k)
        if (buf[stride * static_cast<std::size_t>(y) + k] != kPad) return false;
    return true;
  }
};

// Packed RGB-family source with row padding filled with kPad; `order` gives
// the memory position of R, G, B within the bpp bytes of a pixel.
std::vector<std::uint8_t> make_packed(int w, int h, std::size_t stride, int bpp, const int order[3]) {
  std::vector<std::uint8_t> b(stride * static_cast<std::size_t>(h), kPad);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::uint8_t c[3];
      colour(x, y, c);
      std::uint8_t* p = &b[stride * static_cast<std::size_t>(y) + static_cast<std::size_t>(bpp * x)];
      if (bpp == 4) p[3] = 0x5A;  // X byte
      for (int k = 0; k < 3; ++k) p[order[k]] = c[k];
    }
  return b;
}

}  // namespace

TEST_CASE("RGB-family formats: byte order and padded strides") {
  struct Case { PixelFormat f; int bpp; int order[3]; };
  // order = memory index of R, G, B (DRM names list the MSB first).
  const Case cases[] = {
      {PixelFormat::kRGB888, 3, {2, 1, 0}},   // memory B G R
      {PixelFormat::kBGR888, 3, {0, 1, 2}},   // memory R G B
      {PixelFormat::kXRGB8888, 4, {2, 1, 0}}, // memory B G R X
      {PixelFormat::kXBGR8888, 4, {0, 1, 2}}, // memory R G B X
  };
  const int w = 13, h = 7;
  for (const auto& c : cases) {
    INFO(to_string(c.f));
    const std::size_t sstride = static_cast<std::size_t>(c.bpp * w) + 9;  // odd padding
    auto src = make_packed(w, h, sstride, c.bpp, c.order);
    SourceImage img;
    img.format = c.f;
    img.width = w;
    img.height = h;
    img.planes[0] = {src.data(), sstride, src.size()};
    Dst dst(w, h, 5);
    REQUIRE(convert_to_rgb8(img, dst.buf.data(), dst.stride, dst.buf.size()) == Status::kOk);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        std::uint8_t e[3];
        colour(x, y, e);
        const std::uint8_t* p = dst.px(x, y);
        REQUIRE(p[0] == e[0]);
        REQUIRE(p[1] == e[1]);
        REQUIRE(p[2] == e[2]);
      }
    REQUIRE(dst.padding_intact());
  }
}

TEST_CASE("RGB888 and BGR888 are mirror images of each other") {
  // One pixel, bytes 1,2,3 in memory.
  const std::uint8_t px[3] = {1, 2, 3};
  SourceImage img;
  img.width = 1;
  img.height = 1;
  img.planes[0] = {px, 3, 3};
  std::uint8_t a[3], b[3];
  img.format = PixelFormat::kRGB888;
  REQUIRE(convert_to_rgb8(img, a, 3, 3) == Status::kOk);
  img.format = PixelFormat::kBGR888;
  REQUIRE(convert_to_rgb8(img, b, 3, 3) == Status::kOk);
  REQUIRE(a[0] == 3);  // libcamera RGB888 = memory B,G,R: red is the last byte
  REQUIRE(a[2] == 1);
  REQUIRE(b[0] == 1);
  REQUIRE(b[2] == 3);
  REQUIRE(a[1] == 2);
  REQUIRE(b[1] == 2);
}

TEST_CASE("YUYV on a padded buffer matches a floating-point BT.601 reference") {
  const int w = 10, h = 5;
  const std::size_t stride = 2 * w + 12;
  std::vector<std::uint8_t> src(stride * h, kPad);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; x += 2) {
      std::uint8_t* p = &src[stride * static_cast<std::size_t>(y) + static_cast<std::size_t>(2 * x)];
      p[0] = static_cast<std::uint8_t>(16 + 20 * x + y);   // Y0
      p[1] = static_cast<std::uint8_t>(40 + 25 * x);       // U
      p[2] = static_cast<std::uint8_t>(30 + 21 * x + y);   // Y1
      p[3] = static_cast<std::uint8_t>(220 - 19 * x - 7 * y); // V
    }
  for (bool full : {true, false}) {
    SourceImage img;
    img.format = PixelFormat::kYUYV;
    img.width = w;
    img.height = h;
    img.range = full ? YuvRange::kFull : YuvRange::kLimited;
    img.planes[0] = {src.data(), stride, src.size()};
    Dst dst(w, h, 4);
    REQUIRE(convert_to_rgb8(img, dst.buf.data(), dst.stride, dst.buf.size()) == Status::kOk);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const std::uint8_t* p = &src[stride * static_cast<std::size_t>(y) + static_cast<std::size_t>(2 * (x & ~1))];
        const int Y = (x & 1) ? p[2] : p[0];
        double e[3];
        ref_yuv(Y, p[1], p[3], full, e);
        for (int k = 0; k < 3; ++k) REQUIRE(std::abs(dst.px(x, y)[k] - e[k]) <= 1.0);
      }
    REQUIRE(dst.padding_intact());
  }
}

TEST_CASE("NV12 on padded Y and UV planes matches the reference") {
  const int w = 8, h = 6;
  const std::size_t ys = w + 24, uvs = w + 8;
  std::vector<std::uint8_t> yp(ys * h, kPad), uvp(uvs * (h / 2), kPad);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) yp[ys * y + x] = static_cast<std::uint8_t>(20 + 25 * x + 5 * y);
  for (int y = 0; y < h / 2; ++y)
    for (int x = 0; x < w / 2; ++x) {
      uvp[uvs * y + 2 * x] = static_cast<std::uint8_t>(60 + 30 * x + 20 * y);      // U
      uvp[uvs * y + 2 * x + 1] = static_cast<std::uint8_t>(200 - 35 * x - 10 * y); // V
    }
  SourceImage img;
  img.format = PixelFormat::kNV12;
  img.width = w;
  img.height = h;
  img.planes[0] = {yp.data(), ys, yp.size()};
  img.planes[1] = {uvp.data(), uvs, uvp.size()};
  Dst dst(w, h, 3);
  REQUIRE(convert_to_rgb8(img, dst.buf.data(), dst.stride, dst.buf.size()) == Status::kOk);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double e[3];
      ref_yuv(yp[ys * y + x], uvp[uvs * (y / 2) + 2 * (x / 2)], uvp[uvs * (y / 2) + 2 * (x / 2) + 1], true, e);
      for (int k = 0; k < 3; ++k) REQUIRE(std::abs(dst.px(x, y)[k] - e[k]) <= 1.0);
    }
  REQUIRE(dst.padding_intact());
  // Neutral chroma gives grey = Y exactly.
  std::vector<std::uint8_t> uvn(uvs * (h / 2), 128);
  img.planes[1] = {uvn.data(), uvs, uvn.size()};
  REQUIRE(convert_to_rgb8(img, dst.buf.data(), dst.stride, dst.buf.size()) == Status::kOk);
  REQUIRE(dst.px(3, 4)[0] == yp[ys * 4 + 3]);
  REQUIRE(dst.px(3, 4)[2] == yp[ys * 4 + 3]);
}

TEST_CASE("conversion refuses buffers too small for the format") {
  std::vector<std::uint8_t> src(100, 0), dst(100, kPad);
  SourceImage img;
  img.format = PixelFormat::kRGB888;
  img.width = 4;
  img.height = 3;
  img.planes[0] = {src.data(), 11, src.size()};  // stride < 3*4
  REQUIRE(convert_to_rgb8(img, dst.data(), 12, dst.size()) == Status::kInvalidInput);
  img.planes[0] = {src.data(), 12, 35};  // needs 12*2+12 = 36 bytes
  REQUIRE(convert_to_rgb8(img, dst.data(), 12, dst.size()) == Status::kInvalidInput);
  img.planes[0] = {src.data(), 12, 36};
  REQUIRE(convert_to_rgb8(img, dst.data(), 12, 35) == Status::kInvalidInput);  // dst too small
  REQUIRE(dst[0] == kPad);
  REQUIRE(convert_to_rgb8(img, dst.data(), 12, 36) == Status::kOk);
  img.format = PixelFormat::kYUYV;
  img.width = 3;  // odd width
  img.planes[0] = {src.data(), 8, src.size()};
  REQUIRE(convert_to_rgb8(img, dst.data(), 12, dst.size()) == Status::kInvalidInput);
  img.format = PixelFormat::kNV12;
  img.width = 4;
  img.planes[0] = {src.data(), 4, src.size()};
  img.planes[1] = {nullptr, 4, 0};
  REQUIRE(convert_to_rgb8(img, dst.data(), 12, dst.size()) == Status::kInvalidInput);
}
