// Camera models (see camera.hpp).
#include "objslam/sim/camera.hpp"

#include <cmath>
#include <cstdio>

#include "objslam/io/csv.hpp"
#include "objslam/sim/io_names.hpp"

namespace objslam::sim {

bool camera_preset(const std::string& name, CameraModel& out) {
  CameraModel c;
  c.K.width = 640;
  c.K.height = 480;
  c.depth_scale = 5000;
  if (name == "fr1" || name == "freiburg1") {
    c.K.fx = 517.3, c.K.fy = 516.5, c.K.cx = 318.6, c.K.cy = 255.3;
  } else if (name == "fr2" || name == "freiburg2") {
    c.K.fx = 520.9, c.K.fy = 521.0, c.K.cx = 325.1, c.K.cy = 249.7;
  } else if (name == "fr3" || name == "freiburg3") {
    c.K.fx = 535.4, c.K.fy = 539.2, c.K.cx = 320.1, c.K.cy = 247.6;
  } else {
    return false;
  }
  c.source = "preset " + name;
  out = c;
  return true;
}

bool camera_preset_from_folder(const std::string& dir, CameraModel& out) {
  const std::string n = path_filename(dir);
  const std::size_t p = n.find("freiburg");
  if (p == std::string::npos || p + 8 >= n.size()) return false;
  const char d = n[p + 8];
  if (d < '1' || d > '3') return false;
  if (!camera_preset(std::string("fr") + d, out)) return false;
  out.source = std::string("preset fr") + d + " (from folder name)";
  return true;
}

bool parse_camera_csv(const std::string& text, const std::string& file, CameraModel& out, Diagnostics& diag) {
  CsvTable t;
  if (!t.parse(text, file, {"fx", "fy", "cx", "cy", "width", "height", "depth_scale"}, {}, diag)) return false;
  if (t.rows().empty()) {
    diag.error(file, t.header_line(), "no camera row after the header");
    return false;
  }
  if (t.rows().size() > 1) diag.warning(file, t.rows()[1].line, "more than one camera row; only the first is used");
  const auto& r = t.rows()[0];
  CameraModel c;
  int w = 0, h = 0;
  if (!csv_double(t, r, "fx", file, diag, c.K.fx) || !csv_double(t, r, "fy", file, diag, c.K.fy) ||
      !csv_double(t, r, "cx", file, diag, c.K.cx) || !csv_double(t, r, "cy", file, diag, c.K.cy) ||
      !csv_int(t, r, "width", file, diag, w) || !csv_int(t, r, "height", file, diag, h) ||
      !csv_double(t, r, "depth_scale", file, diag, c.depth_scale)) {
    diag.error(file, r.line, "invalid camera row");
    return false;
  }
  c.K.width = w;
  c.K.height = h;
  if (!(c.K.fx > 0) || !(c.K.fy > 0) || w <= 0 || h <= 0 || !(c.depth_scale > 0)) {
    diag.error(file, r.line, "fx, fy, width, height and depth_scale must be positive");
    return false;
  }
  c.source = file;
  out = c;
  return true;
}

bool read_camera_csv(const std::string& path, CameraModel& out, Diagnostics& diag) {
  std::string text;
  if (!read_text_file(path, text, diag)) return false;
  return parse_camera_csv(text, path, out, diag);
}

std::string camera_csv_text(const CameraModel& c) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "fx,fy,cx,cy,width,height,depth_scale\n%.6f,%.6f,%.6f,%.6f,%d,%d,%.6g\n", c.K.fx,
                c.K.fy, c.K.cx, c.K.cy, c.K.width, c.K.height, c.depth_scale);
  return buf;
}

bool resolve_camera(const std::string& dir, const std::string& option, CameraModel& out, Diagnostics& diag) {
  if (!option.empty()) {
    if (camera_preset(option, out)) return true;
    return read_camera_csv(option, out, diag);
  }
  const std::string csv = join_path(dir, "camera.csv");
  if (path_exists(csv)) return read_camera_csv(csv, out, diag);
  if (camera_preset_from_folder(dir, out)) return true;
  diag.error(dir, 0,
             "no camera: give --camera fr1|fr2|fr3|FILE, add camera.csv, or name the folder "
             "rgbd_dataset_freiburgN_*");
  return false;
}

}  // namespace objslam::sim
