// Detection importers (see importers.hpp).
#include "objslam/sim/importers.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "objslam/io/csv.hpp"
#include "objslam/io/tum.hpp"
#include "objslam/sim/io_names.hpp"

namespace objslam::sim {

const std::vector<std::string>& coco80_names() {
  static const std::vector<std::string> names = {
      "person",        "bicycle",      "car",
      "motorcycle",    "airplane",     "bus",
      "train",         "truck",        "boat",
      "traffic light", "fire hydrant", "stop sign",
      "parking meter", "bench",        "bird",
      "cat",           "dog",          "horse",
      "sheep",         "cow",          "elephant",
      "bear",          "zebra",        "giraffe",
      "backpack",      "umbrella",     "handbag",
      "tie",           "suitcase",     "frisbee",
      "skis",          "snowboard",    "sports ball",
      "kite",          "baseball bat", "baseball glove",
      "skateboard",    "surfboard",    "tennis racket",
      "bottle",        "wine glass",   "cup",
      "fork",          "knife",        "spoon",
      "bowl",          "banana",       "apple",
      "sandwich",      "orange",       "broccoli",
      "carrot",        "hot dog",      "pizza",
      "donut",         "cake",         "chair",
      "couch",         "potted plant", "bed",
      "dining table",  "toilet",       "tv",
      "laptop",        "mouse",        "remote",
      "keyboard",      "cell phone",   "microwave",
      "oven",          "toaster",      "sink",
      "refrigerator",  "book",         "clock",
      "vase",          "scissors",     "teddy bear",
      "hair drier",    "toothbrush"};
  return names;
}

bool read_class_names(const std::string& path, std::vector<std::string>& out, Diagnostics& diag) {
  std::string text;
  if (!read_text_file(path, text, diag)) return false;
  out.clear();
  for (const auto& l : split_lines(text)) {
    if (is_blank_or_comment(l.text)) continue;
    std::string s = trim(l.text);
    // "id: name" / "id name" (YOLO data yaml): strip a leading integer id.
    std::size_t k = 0;
    while (k < s.size() && s[k] >= '0' && s[k] <= '9') ++k;
    if (k > 0 && k < s.size() && (s[k] == ':' || s[k] == ' ' || s[k] == '\t')) {
      int id = 0;
      parse_int(s.substr(0, k), id);
      if (id != static_cast<int>(out.size()))
        diag.warning(path, l.number, "class id " + std::to_string(id) + " out of sequence (expected " +
                                         std::to_string(out.size()) + ")");
      s = trim(s.substr(k + 1));
    }
    if (s.size() >= 2 && (s.front() == '\'' || s.front() == '"') && s.back() == s.front()) s = s.substr(1, s.size() - 2);
    if (s.empty()) {
      diag.warning(path, l.number, "empty class name; line skipped");
      continue;
    }
    out.push_back(s);
  }
  if (out.empty()) diag.error(path, 0, "no class names");
  return !out.empty();
}

bool stem_times_from_rgb_list(const std::string& rgb_txt, std::map<std::string, std::int64_t>& out,
                              Diagnostics& diag) {
  std::vector<TimedPath> list;
  if (!read_tum_list(rgb_txt, list, diag)) return false;
  for (const auto& e : list) out[path_stem(e.path)] = e.t_ns;
  return true;
}

namespace {

const std::vector<std::string>& names_of(const ImportOptions& opt) {
  return opt.class_names.empty() ? coco80_names() : opt.class_names;
}

/// Class field: an id into the names, or (allow_name) a name itself.
bool class_label(const std::string& field, const ImportOptions& opt, bool allow_name, std::string& label,
                 std::string& why) {
  const auto& names = names_of(opt);
  int id = 0;
  if (parse_int(field, id)) {
    if (id < 0 || static_cast<std::size_t>(id) >= names.size()) {
      why = "class id " + field + " outside 0.." + std::to_string(names.size() - 1);
      return false;
    }
    label = names[static_cast<std::size_t>(id)];
    return true;
  }
  if (allow_name && !field.empty()) {
    label = field;
    return true;
  }
  why = "class '" + field + "' is not an integer id";
  return false;
}

void clip(const ImportOptions& opt, Box& b) {
  if (opt.image_width <= 0 || opt.image_height <= 0) return;
  const double w = opt.image_width, h = opt.image_height;
  b[0] = std::clamp(b[0], 0.0, w);
  b[2] = std::clamp(b[2], 0.0, w);
  b[1] = std::clamp(b[1], 0.0, h);
  b[3] = std::clamp(b[3], 0.0, h);
}

/// Validates and appends (min_score filter, label list check).
void emit(DetectionRow d, const ImportOptions& opt, const std::string& file, long line, std::vector<DetectionRow>& out,
          Diagnostics& diag, const std::string& context = std::string()) {
  clip(opt, d.box);
  std::string why;
  DetectionReadOptions vo;
  if (!validate_detection(d, vo, why)) {
    diag.warning(file, line, context + why + (context.empty() ? "; line skipped" : "; skipped"));
    return;
  }
  if (d.score < opt.min_score) return;
  d.line = line;
  out.push_back(std::move(d));
}

bool numbers(const std::vector<std::string>& f, std::size_t first, std::size_t count, double* v,
             const std::string& file, long line, Diagnostics& diag) {
  for (std::size_t k = 0; k < count; ++k) {
    if (!parse_double(f[first + k], v[k])) {
      diag.warning(file, line,
                   "field " + std::to_string(first + k + 1) + ": '" + f[first + k] +
                       "' is not a finite number; line skipped");
      return false;
    }
  }
  return true;
}

using TxtParser = bool (*)(const std::string&, const std::string&, std::int64_t, const ImportOptions&,
                           std::vector<DetectionRow>&, Diagnostics&);

bool import_folder(const std::string& dir, const ImportOptions& opt, TxtParser parse, std::vector<DetectionRow>& out,
                   Diagnostics& diag) {
  if (!is_directory(dir)) {
    diag.error(dir, 0, "not a folder");
    return false;
  }
  const auto files = list_files(dir, ".txt");
  if (files.empty()) {
    diag.error(dir, 0, "no .txt files");
    return false;
  }
  std::vector<DetectionRow> rows;
  for (const auto& name : files) {
    const std::string path = join_path(dir, name);
    const std::string stem = path_stem(name);
    std::int64_t t = 0;
    auto it = opt.stem_times.find(stem);
    if (it != opt.stem_times.end()) {
      t = it->second;
    } else if (!parse_timestamp_ns(stem, t)) {
      diag.warning(path, 0, "file name is not a timestamp and not in the rgb list; file skipped");
      continue;
    }
    std::string text;
    if (!read_text_file(path, text, diag)) continue;
    parse(text, path, t, opt, rows, diag);
  }
  std::stable_sort(rows.begin(), rows.end(), [](const DetectionRow& a, const DetectionRow& b) { return a.t_ns < b.t_ns; });
  out.insert(out.end(), rows.begin(), rows.end());
  return true;
}

}  // namespace

bool parse_yolo_txt(const std::string& text, const std::string& file, std::int64_t t_ns, const ImportOptions& opt,
                    std::vector<DetectionRow>& out, Diagnostics& diag) {
  if (opt.image_width <= 0 || opt.image_height <= 0) {
    diag.error(file, 0, "YOLO boxes are normalised: the image size is needed (--image-size WxH or --camera)");
    return false;
  }
  for (const auto& l : split_lines(text)) {
    if (is_blank_or_comment(l.text)) continue;
    const auto f = split_ws(l.text);
    if (f.size() != 5 && f.size() != 6) {
      diag.warning(file, l.number,
                   "expected 5 or 6 fields (class cx cy w h [conf]), got " + std::to_string(f.size()) + "; line skipped");
      continue;
    }
    DetectionRow d;
    d.t_ns = t_ns;
    std::string why;
    if (!class_label(f[0], opt, false, d.label, why)) {
      diag.warning(file, l.number, why + "; line skipped");
      continue;
    }
    double v[5] = {0, 0, 0, 0, 1.0};
    if (!numbers(f, 1, f.size() - 1, v, file, l.number, diag)) continue;
    if (v[2] < 0 || v[3] < 0 || v[0] < 0 || v[1] < 0 || v[0] > 1 || v[1] > 1) {
      diag.warning(file, l.number, "normalised centre outside [0, 1] or negative size; line skipped");
      continue;
    }
    const double W = opt.image_width, H = opt.image_height;
    d.box = Box((v[0] - v[2] / 2) * W, (v[1] - v[3] / 2) * H, (v[0] + v[2] / 2) * W, (v[1] + v[3] / 2) * H);
    d.score = v[4];
    emit(d, opt, file, l.number, out, diag);
  }
  return true;
}

bool parse_eao_txt(const std::string& text, const std::string& file, std::int64_t t_ns, const ImportOptions& opt,
                   std::vector<DetectionRow>& out, Diagnostics& diag) {
  for (const auto& l : split_lines(text)) {
    if (is_blank_or_comment(l.text)) continue;
    const auto f = split_ws(l.text);
    if (f.size() != 6) {
      diag.warning(file, l.number,
                   "expected 6 fields (class x y w h score), got " + std::to_string(f.size()) + "; line skipped");
      continue;
    }
    DetectionRow d;
    d.t_ns = t_ns;
    std::string why;
    if (!class_label(f[0], opt, true, d.label, why)) {
      diag.warning(file, l.number, why + "; line skipped");
      continue;
    }
    double v[5];
    if (!numbers(f, 1, 5, v, file, l.number, diag)) continue;
    if (!(v[2] > 0) || !(v[3] > 0)) {
      diag.warning(file, l.number, "inverted or empty box (w and h must be positive); line skipped");
      continue;
    }
    d.box = Box(v[0], v[1], v[0] + v[2], v[1] + v[3]);
    d.score = v[4];
    emit(d, opt, file, l.number, out, diag);
  }
  return true;
}

bool parse_ellipsoid_txt(const std::string& text, const std::string& file, std::int64_t t_ns,
                         const ImportOptions& opt, std::vector<DetectionRow>& out, Diagnostics& diag) {
  for (const auto& l : split_lines(text)) {
    if (is_blank_or_comment(l.text)) continue;
    const auto f = split_ws(l.text);
    if (f.size() != 7 && f.size() != 8) {
      diag.warning(file, l.number,
                   "expected 7 or 8 fields (id x1 y1 x2 y2 class prob [instance]), got " + std::to_string(f.size()) +
                       "; line skipped");
      continue;
    }
    DetectionRow d;
    d.t_ns = t_ns;
    std::string why;
    if (!class_label(f[5], opt, false, d.label, why)) {
      diag.warning(file, l.number, why + "; line skipped");
      continue;
    }
    double v[4];
    if (!numbers(f, 1, 4, v, file, l.number, diag) || !numbers(f, 6, 1, &d.score, file, l.number, diag)) continue;
    if (f.size() == 8 && !parse_int(f[7], d.instance)) {
      diag.warning(file, l.number, "field 8: instance '" + f[7] + "' is not an integer; line skipped");
      continue;
    }
    d.box = Box(v[0], v[1], v[2], v[3]);
    emit(d, opt, file, l.number, out, diag);
  }
  return true;
}

bool parse_oaslam_json(const std::string& text, const std::string& file, const ImportOptions& opt,
                       std::vector<DetectionRow>& out, Diagnostics& diag) {
  JsonValue doc;
  std::string err;
  if (!parse_json(text, doc, err)) {
    const std::size_t sp = err.find(':');
    long line = 0;
    if (err.compare(0, 5, "line ") == 0 && sp != std::string::npos) line = std::atol(err.c_str() + 5);
    diag.error(file, line, "malformed JSON: " + (sp != std::string::npos ? trim(err.substr(sp + 1)) : err));
    return false;
  }
  if (doc.type != JsonValue::Type::kArray) {
    diag.error(file, doc.line, "expected a JSON list of frames");
    return false;
  }
  std::vector<DetectionRow> rows;
  for (std::size_t k = 0; k < doc.array.size(); ++k) {
    const JsonValue& fr = doc.array[k];
    const std::string where = "frame " + std::to_string(k);
    const JsonValue* fn = fr.get("file_name");
    const JsonValue* dets = fr.get("detections");
    if (!fn || fn->type != JsonValue::Type::kString || !dets || dets->type != JsonValue::Type::kArray) {
      diag.warning(file, fr.line, where + ": needs \"file_name\" (string) and \"detections\" (list); frame skipped");
      continue;
    }
    const std::string stem = path_stem(fn->string);
    std::int64_t t = 0;
    auto it = opt.stem_times.find(stem);
    if (it != opt.stem_times.end()) {
      t = it->second;
    } else if (!parse_timestamp_ns(stem, t)) {
      diag.warning(file, fn->line,
                   where + ": file_name '" + fn->string + "' is not a timestamp and not in the rgb list; frame skipped");
      continue;
    }
    for (std::size_t j = 0; j < dets->array.size(); ++j) {
      const JsonValue& d = dets->array[j];
      const std::string wd = where + " (" + fn->string + ") detection " + std::to_string(j);
      const JsonValue* cid = d.get("category_id");
      const JsonValue* sc = d.get("detection_score");
      const JsonValue* bb = d.get("bbox");
      if (!cid || cid->type != JsonValue::Type::kNumber || !sc || sc->type != JsonValue::Type::kNumber || !bb ||
          bb->type != JsonValue::Type::kArray || bb->array.size() != 4) {
        diag.warning(file, d.line,
                     wd + ": needs numeric \"category_id\", \"detection_score\" and a 4-number \"bbox\"; skipped");
        continue;
      }
      bool num = true;
      for (const auto& x : bb->array) num = num && x.type == JsonValue::Type::kNumber;
      if (!num) {
        diag.warning(file, bb->line, wd + ": bbox values must be numbers; skipped");
        continue;
      }
      const double idf = cid->number;
      if (idf != std::floor(idf) || idf < 0 || idf >= static_cast<double>(names_of(opt).size())) {
        diag.warning(file, cid->line,
                     wd + ": category_id outside 0.." + std::to_string(names_of(opt).size() - 1) + "; skipped");
        continue;
      }
      DetectionRow r;
      r.t_ns = t;
      r.label = names_of(opt)[static_cast<std::size_t>(idf)];
      r.score = sc->number;
      r.box = Box(bb->array[0].number, bb->array[1].number, bb->array[2].number, bb->array[3].number);
      emit(r, opt, file, d.line, rows, diag, wd + ": ");
    }
  }
  std::stable_sort(rows.begin(), rows.end(), [](const DetectionRow& a, const DetectionRow& b) { return a.t_ns < b.t_ns; });
  out.insert(out.end(), rows.begin(), rows.end());
  return true;
}

bool import_yolo(const std::string& dir, const ImportOptions& opt, std::vector<DetectionRow>& out, Diagnostics& diag) {
  if (opt.image_width <= 0 || opt.image_height <= 0) {
    diag.error(dir, 0, "YOLO boxes are normalised: the image size is needed (--image-size WxH or --camera)");
    return false;
  }
  return import_folder(dir, opt, &parse_yolo_txt, out, diag);
}
bool import_eao(const std::string& dir, const ImportOptions& opt, std::vector<DetectionRow>& out, Diagnostics& diag) {
  return import_folder(dir, opt, &parse_eao_txt, out, diag);
}
bool import_ellipsoid(const std::string& dir, const ImportOptions& opt, std::vector<DetectionRow>& out,
                      Diagnostics& diag) {
  return import_folder(dir, opt, &parse_ellipsoid_txt, out, diag);
}
bool import_oaslam(const std::string& path, const ImportOptions& opt, std::vector<DetectionRow>& out,
                   Diagnostics& diag) {
  std::string text;
  if (!read_text_file(path, text, diag)) return false;
  return parse_oaslam_json(text, path, opt, out, diag);
}

}  // namespace objslam::sim
