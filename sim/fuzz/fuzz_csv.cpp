// libFuzzer target: the header-checked CSV readers (detections.csv,
// objects.csv, camera.csv). Invariants checked on what they accept.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "objslam/io/csv.hpp"
#include "objslam/io/detections.hpp"
#include "objslam/sim/camera.hpp"
#include "objslam/sim/io_names.hpp"
#include "objslam/sim/objects.hpp"

using namespace objslam::sim;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  {
    Diagnostics d;
    std::vector<DetectionRow> rows;
    DetectionReadOptions opt;
    if (size % 2) opt.labels = {"chair", "cup"};
    parse_detections_csv(text, "fuzz.csv", opt, rows, d);
    for (const auto& r : rows) {
      std::string why;
      if (!validate_detection(r, opt, why) || r.line <= 0) std::abort();
    }
    // writing what was accepted must not crash and must give a valid header
    const std::string out = detections_csv_text(rows);
    Diagnostics d2;
    std::vector<DetectionRow> back;
    if (!parse_detections_csv(out, "out.csv", {}, back, d2)) std::abort();
  }
  {
    Diagnostics d;
    std::vector<ObjectRow> rows;
    parse_objects_csv(text, "fuzz.csv", rows, d);
    for (const auto& o : rows) {
      if (!(o.d.minCoeff() > 0) || std::abs(o.q.norm() - 1.0) > 1e-9 || !o.c.allFinite()) std::abort();
    }
  }
  {
    Diagnostics d;
    CameraModel c;
    if (parse_camera_csv(text, "fuzz.csv", c, d) && !c.valid()) std::abort();
  }
  {
    bool ok;
    split_csv(text, &ok);
    double v;
    if (parse_double(text, v) && !std::isfinite(v)) std::abort();
    std::int64_t t;
    if (parse_timestamp_ns(text, t) && t < 0) std::abort();
  }
  return 0;
}
