// Binary PGM/PPM (see pgm.hpp).
#include "objslam/sim/pgm.hpp"

#include <cstdio>

#include "objslam/io/atomic_file.hpp"
#include "objslam/sim/io_names.hpp"

namespace objslam::sim {

std::vector<std::uint8_t> PnmImage::bytes() const {
  std::vector<std::uint8_t> b(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) b[i] = static_cast<std::uint8_t>(samples[i] & 0xffu);
  return b;
}

namespace {
bool is_ws(std::uint8_t c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f'; }

/// Reads one header integer, skipping blanks and '#' comments.
bool header_int(const std::uint8_t* d, std::size_t n, std::size_t& i, long& v) {
  while (i < n) {
    if (is_ws(d[i])) {
      ++i;
    } else if (d[i] == '#') {
      while (i < n && d[i] != '\n' && d[i] != '\r') ++i;
    } else {
      break;
    }
  }
  if (i >= n || d[i] < '0' || d[i] > '9') return false;
  v = 0;
  while (i < n && d[i] >= '0' && d[i] <= '9') {
    v = v * 10 + (d[i] - '0');
    if (v > 1000000) return false;
    ++i;
  }
  return true;
}
}  // namespace

bool decode_pnm(const std::uint8_t* d, std::size_t n, PnmImage& out, std::string& err) {
  if (n < 2 || d[0] != 'P' || (d[1] != '5' && d[1] != '6')) {
    err = "not a binary PGM/PPM (magic P5 or P6)";
    return false;
  }
  const int channels = d[1] == '5' ? 1 : 3;
  std::size_t i = 2;
  long w = 0, h = 0, maxval = 0;
  if (!header_int(d, n, i, w) || !header_int(d, n, i, h) || !header_int(d, n, i, maxval)) {
    err = "malformed header (width height maxval)";
    return false;
  }
  if (i >= n || !is_ws(d[i])) {
    err = "malformed header (no blank after maxval)";
    return false;
  }
  ++i;  // exactly one whitespace byte before the raster
  if (w <= 0 || h <= 0 || w > 32768 || h > 32768 ||
      static_cast<long long>(w) * h * channels > (1LL << 28)) {
    err = "invalid image size " + std::to_string(w) + "x" + std::to_string(h);
    return false;
  }
  if (maxval < 1 || maxval > 65535) {
    err = "maxval " + std::to_string(maxval) + " outside 1..65535";
    return false;
  }
  const std::size_t count = static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * static_cast<std::size_t>(channels);
  const std::size_t bps = maxval > 255 ? 2 : 1;
  if (n - i < count * bps) {
    err = "truncated raster: need " + std::to_string(count * bps) + " bytes, have " + std::to_string(n - i);
    return false;
  }
  out.width = static_cast<int>(w);
  out.height = static_cast<int>(h);
  out.channels = channels;
  out.maxval = static_cast<int>(maxval);
  out.samples.resize(count);
  const std::uint8_t* p = d + i;
  if (bps == 2) {
    for (std::size_t k = 0; k < count; ++k)
      out.samples[k] = static_cast<std::uint16_t>((static_cast<unsigned>(p[2 * k]) << 8) | p[2 * k + 1]);
  } else {
    for (std::size_t k = 0; k < count; ++k) out.samples[k] = p[k];
  }
  return true;
}

bool read_pnm(const std::string& path, PnmImage& out, std::string& err) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) {
    err = "cannot open";
    return false;
  }
  std::string buf;
  char chunk[1 << 16];
  std::size_t n;
  while ((n = std::fread(chunk, 1, sizeof chunk, f)) > 0) buf.append(chunk, n);
  std::fclose(f);
  return decode_pnm(reinterpret_cast<const std::uint8_t*>(buf.data()), buf.size(), out, err);
}

std::string encode_pgm16(int width, int height, const std::uint16_t* s) {
  std::string o = "P5\n" + std::to_string(width) + " " + std::to_string(height) + "\n65535\n";
  const std::size_t count = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  o.reserve(o.size() + 2 * count);
  for (std::size_t k = 0; k < count; ++k) {
    o.push_back(static_cast<char>(s[k] >> 8));
    o.push_back(static_cast<char>(s[k] & 0xffu));
  }
  return o;
}

std::string encode_pnm8(int width, int height, int channels, const std::uint8_t* s) {
  std::string o = std::string(channels == 3 ? "P6\n" : "P5\n") + std::to_string(width) + " " + std::to_string(height) +
                  "\n255\n";
  const std::size_t count =
      static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * static_cast<std::size_t>(channels);
  o.append(reinterpret_cast<const char*>(s), count);
  return o;
}

bool write_pgm16(const std::string& path, int width, int height, const std::uint16_t* samples, Diagnostics& diag) {
  return write_file_atomic(path, encode_pgm16(width, height, samples), diag);
}

bool write_pnm8(const std::string& path, int width, int height, int channels, const std::uint8_t* samples,
                Diagnostics& diag) {
  return write_file_atomic(path, encode_pnm8(width, height, channels, samples), diag);
}

}  // namespace objslam::sim
