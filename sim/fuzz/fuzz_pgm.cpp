// libFuzzer target: the binary PGM/PPM decoder; decoded images re-encode to
// the same samples.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "objslam/sim/pgm.hpp"

using namespace objslam::sim;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  PnmImage im;
  std::string err;
  if (!decode_pnm(data, size, im, err)) return 0;
  const std::size_t n = static_cast<std::size_t>(im.width) * static_cast<std::size_t>(im.height) *
                        static_cast<std::size_t>(im.channels);
  if (im.samples.size() != n) std::abort();
  if (im.channels == 1 && im.sixteen_bit()) {
    const std::string enc = encode_pgm16(im.width, im.height, im.samples.data());
    PnmImage back;
    if (!decode_pnm(reinterpret_cast<const std::uint8_t*>(enc.data()), enc.size(), back, err)) std::abort();
    if (back.samples != im.samples) std::abort();
  }
  return 0;
}
