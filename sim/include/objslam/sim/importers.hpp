#pragma once
// Detection importers: other systems' detection files -> DetectionRow lists
// (then detections.csv via write_detections_csv). `objslam import KIND ...`
// (apps/commands/import_command.cpp) is the command-line front end.
//
//   yolo       folder of ultralytics save_txt files <stem>.txt, one line per
//              box "class cx cy w h [conf]" normalised to [0, 1] (class: id
//              into the class names); needs the image size; conf absent -> 1.
//   oaslam     OA-SLAM / VOOM JSON: [{"file_name": "<t>.png", "detections":
//              [{"category_id": id, "detection_score": s, "bbox": [x1, y1,
//              x2, y2]}, ...]}, ...]
//   eao        EAO-SLAM folder of <stem>.txt, "class x y w h score" (x, y top
//              left, pixels; class an id or a name)
//   ellipsoid  EllipsoidSLAM bbox/ folder of <t>.txt, "id x1 y1 x2 y2 class
//              prob [instance]" (class: COCO id from 0)
// A file's timestamp is its stem ("1341841278.8427.txt"), or, when an
// rgb.txt is given, the timestamp of the rgb.txt entry with the same stem.
// Class ids index the class-names list (default: the 80 COCO names, in id
// order). Malformed lines are warnings "file:line: ..." and skipped.
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "objslam/io/detections.hpp"
#include "objslam/io/diag.hpp"
#include "objslam/sim/io_names.hpp"

namespace objslam::sim {

/// The 80 COCO class names in id order (0 = person ... 79 = toothbrush).
const std::vector<std::string>& coco80_names();
/// Class names, one per line ('#' comments and blank lines skipped; a line
/// "id: name" or "id name" as in YOLO data yaml files is accepted too).
bool read_class_names(const std::string& path, std::vector<std::string>& out, Diagnostics& diag);

struct ImportOptions {
  std::vector<std::string> class_names;  ///< empty: COCO-80
  int image_width = 0, image_height = 0; ///< needed by yolo; others: clip boxes when set
  double min_score = 0;                  ///< rows below are dropped (not reported)
  /// Optional stem -> timestamp map (from an rgb.txt, see stem_times_from_rgb_list).
  std::map<std::string, std::int64_t> stem_times;
};

/// Reads an rgb.txt into a stem -> timestamp map.
bool stem_times_from_rgb_list(const std::string& rgb_txt, std::map<std::string, std::int64_t>& out,
                              Diagnostics& diag);

// One file / text each (t_ns: the frame's timestamp).
bool parse_yolo_txt(const std::string& text, const std::string& file, std::int64_t t_ns, const ImportOptions& opt,
                    std::vector<DetectionRow>& out, Diagnostics& diag);
bool parse_eao_txt(const std::string& text, const std::string& file, std::int64_t t_ns, const ImportOptions& opt,
                   std::vector<DetectionRow>& out, Diagnostics& diag);
bool parse_ellipsoid_txt(const std::string& text, const std::string& file, std::int64_t t_ns,
                         const ImportOptions& opt, std::vector<DetectionRow>& out, Diagnostics& diag);
bool parse_oaslam_json(const std::string& text, const std::string& file, const ImportOptions& opt,
                       std::vector<DetectionRow>& out, Diagnostics& diag);

// Whole inputs: a folder of per-frame .txt files, or the JSON file. Output
// sorted by timestamp (stable). False with an error when unreadable.
bool import_yolo(const std::string& dir, const ImportOptions& opt, std::vector<DetectionRow>& out, Diagnostics& diag);
bool import_eao(const std::string& dir, const ImportOptions& opt, std::vector<DetectionRow>& out, Diagnostics& diag);
bool import_ellipsoid(const std::string& dir, const ImportOptions& opt, std::vector<DetectionRow>& out,
                      Diagnostics& diag);
bool import_oaslam(const std::string& path, const ImportOptions& opt, std::vector<DetectionRow>& out,
                   Diagnostics& diag);

/// A small JSON document model that keeps each value's line number (so that
/// diagnostics name "file:line"). Depth is limited to 200 levels.
struct JsonValue {
  enum class Type { kNull, kBool, kNumber, kString, kArray, kObject };
  Type type = Type::kNull;
  long line = 0;
  bool b = false;
  double number = 0;
  std::string string;
  std::vector<JsonValue> array;
  std::vector<std::pair<std::string, JsonValue>> object;  ///< in file order
  /// Member by key (first occurrence) or nullptr.
  const JsonValue* get(const std::string& key) const;
};
/// False with `err` ("line N: ...") on malformed JSON (incl. trailing junk,
/// numbers that are not finite doubles).
bool parse_json(const std::string& text, JsonValue& out, std::string& err);

}  // namespace objslam::sim

namespace objslam::sim {

// The `objslam import` command is apps/commands (objslam/apps/commands.hpp).

}  // namespace objslam::sim
