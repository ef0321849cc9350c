// libFuzzer target: the JSON parser and the OA-SLAM JSON importer.
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "objslam/sim/importers.hpp"

using namespace objslam::sim;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  JsonValue v;
  std::string err;
  if (!parse_json(text, v, err) && err.empty()) std::abort();
  Diagnostics d;
  std::vector<DetectionRow> rows;
  ImportOptions opt;
  if (size % 3 == 0) {
    opt.image_width = 64;
    opt.image_height = 48;
  }
  parse_oaslam_json(text, "fuzz.json", opt, rows, d);
  for (const auto& r : rows) {
    std::string why;
    if (!validate_detection(r, {}, why)) std::abort();
  }
  // the per-frame text importers on the same bytes
  rows.clear();
  opt.image_width = 64;
  opt.image_height = 48;
  parse_yolo_txt(text, "y.txt", 1, opt, rows, d);
  parse_eao_txt(text, "e.txt", 1, opt, rows, d);
  parse_ellipsoid_txt(text, "b.txt", 1, opt, rows, d);
  for (const auto& r : rows) {
    std::string why;
    if (!validate_detection(r, {}, why)) std::abort();
  }
  return 0;
}
