#pragma once
// Binary PGM (P5) and PPM (P6) images without OpenCV: 8-bit (maxval <= 255)
// and 16-bit (maxval 256..65535, big-endian samples as the Netpbm spec says).
// Used for depth (16-bit .pgm: TUM-style raw units, 3RScan .depth.pgm) in the
// cross-built golden tests, where no image library is linked.
#include <cstdint>
#include <string>
#include <vector>

#include "objslam/io/diag.hpp"
#include "objslam/sim/io_names.hpp"

namespace objslam::sim {

struct PnmImage {
  int width = 0, height = 0;
  int channels = 0;     ///< 1 (P5) or 3 (P6)
  int maxval = 0;
  /// Samples row-major, channels interleaved, host order; 8-bit images store
  /// their samples widened to uint16 as well (see bytes()).
  std::vector<std::uint16_t> samples;
  bool sixteen_bit() const { return maxval > 255; }
  /// 8-bit samples (valid when !sixteen_bit()).
  std::vector<std::uint8_t> bytes() const;
};

/// Decodes a P5/P6 image from memory; false with `err` on malformed input
/// (bad magic, header fields, maxval outside 1..65535, truncated data,
/// sizes over 32768 or over 2^28 samples).
bool decode_pnm(const std::uint8_t* data, std::size_t size, PnmImage& out, std::string& err);
bool read_pnm(const std::string& path, PnmImage& out, std::string& err);

/// Encodes a 16-bit single-channel P5 (maxval 65535).
std::string encode_pgm16(int width, int height, const std::uint16_t* samples);
/// Encodes an 8-bit P5 (channels 1) or P6 (channels 3).
std::string encode_pnm8(int width, int height, int channels, const std::uint8_t* samples);
/// Atomic writes of the encodings above; false (and an error naming path in
/// diag) on failure.
bool write_pgm16(const std::string& path, int width, int height, const std::uint16_t* samples, Diagnostics& diag);
bool write_pnm8(const std::string& path, int width, int height, int channels, const std::uint8_t* samples,
                Diagnostics& diag);

}  // namespace objslam::sim
