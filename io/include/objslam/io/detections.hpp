#pragma once
// detections.csv: header  timestamp,label,score,xmin,ymin,xmax,ymax[,instance]
//   timestamp  seconds (the frame's rgb timestamp; matched to the nearest
//              frame within 0.02 s), label  class name (free text; quoted
//              when it contains a comma), score in [0, 1], box in pixels with
//              xmin < xmax, ymin < ymax, all >= 0; instance  optional int
//              ground-truth identity (-1 or empty: unknown), read only by
//              --association oracle.
// Columns may come in any order. Malformed rows are warnings and skipped:
// wrong field count, non-numeric/NaN/Inf, negative or inverted (empty) box,
// score outside [0, 1], label empty or longer than 47 bytes, label not in the
// given label list, timestamp smaller than the previous row's (out of order:
// the row is KEPT, frames are matched by time, but the file is reported).
#include <cstdint>
#include <string>
#include <vector>

#include "objslam/core/types.hpp"
#include "objslam/io/diag.hpp"

namespace objslam::io {

struct DetectionRow {
  std::int64_t t_ns = 0;
  std::string label;
  double score = 0;
  Box box = Box::Zero();  ///< xmin, ymin, xmax, ymax
  int instance = -1;
  long line = 0;          ///< source line (0 when not read from a file)
};

struct DetectionReadOptions {
  /// When non-empty, a label not in this list is reported and the row skipped.
  std::vector<std::string> labels;
};

/// Checks one detection; on failure returns false and sets `why`.
bool validate_detection(const DetectionRow& d, const DetectionReadOptions& opt, std::string& why);

bool parse_detections_csv(const std::string& text, const std::string& file, const DetectionReadOptions& opt,
                          std::vector<DetectionRow>& out, Diagnostics& diag);
bool read_detections_csv(const std::string& path, const DetectionReadOptions& opt, std::vector<DetectionRow>& out,
                         Diagnostics& diag);

/// detections.csv text: rows in the given order, timestamp with 6 decimals
/// (exact from ns), score %.6f, box %.3f; the instance column is written when
/// any row has instance >= 0.
std::string detections_csv_text(const std::vector<DetectionRow>& rows);
/// Atomic write of detections_csv_text(); false (and an error in diag) on failure.
bool write_detections_csv(const std::string& path, const std::vector<DetectionRow>& rows, Diagnostics& diag);

/// Conversion to the core's fixed-size detection.
Detection to_core(const DetectionRow& r);

}  // namespace objslam::io
