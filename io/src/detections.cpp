// detections.csv (see detections.hpp).
#include "objslam/io/detections.hpp"

#include <algorithm>
#include <cstdio>

#include "objslam/io/atomic_file.hpp"
#include "objslam/io/csv.hpp"

namespace objslam::io {

bool validate_detection(const DetectionRow& d, const DetectionReadOptions& opt, std::string& why) {
  if (!d.box.allFinite()) {
    why = "box is not finite";
    return false;
  }
  if (d.box[0] < 0 || d.box[1] < 0 || d.box[2] < 0 || d.box[3] < 0) {
    why = "negative box coordinate";
    return false;
  }
  if (!(d.box[2] > d.box[0]) || !(d.box[3] > d.box[1])) {
    why = "inverted or empty box (need xmin < xmax and ymin < ymax)";
    return false;
  }
  if (!(d.score >= 0.0 && d.score <= 1.0)) {
    why = "score outside [0, 1]";
    return false;
  }
  if (d.label.empty()) {
    why = "empty label";
    return false;
  }
  if (d.label.size() + 1 > cap::kLabelBytes) {
    why = "label longer than " + std::to_string(cap::kLabelBytes - 1) + " bytes";
    return false;
  }
  if (!opt.labels.empty() && std::find(opt.labels.begin(), opt.labels.end(), d.label) == opt.labels.end()) {
    why = "unknown label '" + d.label + "'";
    return false;
  }
  return true;
}

bool parse_detections_csv(const std::string& text, const std::string& file, const DetectionReadOptions& opt,
                          std::vector<DetectionRow>& out, Diagnostics& diag) {
  CsvTable t;
  if (!t.parse(text, file, {"timestamp", "label", "score", "xmin", "ymin", "xmax", "ymax"}, {"instance"}, diag))
    return false;
  const int c_ts = t.column("timestamp"), c_label = t.column("label"), c_inst = t.column("instance");
  bool have_prev = false;
  std::int64_t prev = 0;
  long prev_line = 0;
  for (const auto& r : t.rows()) {
    DetectionRow d;
    d.line = r.line;
    const std::string& ts = r.fields[static_cast<std::size_t>(c_ts)];
    if (!parse_timestamp_ns(ts, d.t_ns)) {
      diag.warning(file, r.line, "column 'timestamp': '" + ts + "' is not a valid time in seconds; line skipped");
      continue;
    }
    d.label = r.fields[static_cast<std::size_t>(c_label)];
    if (!csv_double(t, r, "score", file, diag, d.score) || !csv_double(t, r, "xmin", file, diag, d.box[0]) ||
        !csv_double(t, r, "ymin", file, diag, d.box[1]) || !csv_double(t, r, "xmax", file, diag, d.box[2]) ||
        !csv_double(t, r, "ymax", file, diag, d.box[3]))
      continue;
    if (c_inst >= 0) {
      const std::string& s = r.fields[static_cast<std::size_t>(c_inst)];
      if (!s.empty() && !csv_int(t, r, "instance", file, diag, d.instance)) continue;
    }
    std::string why;
    if (!validate_detection(d, opt, why)) {
      diag.warning(file, r.line, why + "; line skipped");
      continue;
    }
    if (have_prev && d.t_ns < prev) {
      diag.warning(file, r.line,
                   "timestamp " + ts + " out of order (previous " + format_timestamp(prev) + " at line " +
                       std::to_string(prev_line) + "); row kept");
    }
    have_prev = true;
    prev = std::max(prev, d.t_ns);
    prev_line = r.line;
    out.push_back(std::move(d));
  }
  return true;
}

bool read_detections_csv(const std::string& path, const DetectionReadOptions& opt, std::vector<DetectionRow>& out,
                         Diagnostics& diag) {
  std::string text;
  if (!read_text_file(path, text, diag)) return false;
  return parse_detections_csv(text, path, opt, out, diag);
}

std::string detections_csv_text(const std::vector<DetectionRow>& rows) {
  const bool inst = std::any_of(rows.begin(), rows.end(), [](const DetectionRow& r) { return r.instance >= 0; });
  std::string s = inst ? "timestamp,label,score,xmin,ymin,xmax,ymax,instance\n"
                       : "timestamp,label,score,xmin,ymin,xmax,ymax\n";
  char buf[256];
  for (const auto& r : rows) {
    s += format_timestamp(r.t_ns);
    s += ',';
    s += csv_quote(r.label);
    std::snprintf(buf, sizeof buf, ",%.6f,%.3f,%.3f,%.3f,%.3f", r.score, r.box[0], r.box[1], r.box[2], r.box[3]);
    s += buf;
    if (inst) s += "," + std::to_string(r.instance);
    s += '\n';
  }
  return s;
}

bool write_detections_csv(const std::string& path, const std::vector<DetectionRow>& rows, Diagnostics& diag) {
  return write_file_atomic(path, detections_csv_text(rows), diag);
}

Detection to_core(const DetectionRow& r) {
  Detection d;
  d.box = r.box;
  d.label.set(r.label.c_str());
  d.score = r.score;
  d.instance = r.instance;
  return d;
}

}  // namespace objslam::io
