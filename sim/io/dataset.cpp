// Dataset folders: TUM RGB-D layout and 3RScan sequences (see dataset.hpp).
#include "objslam/sim/dataset.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "objslam/core/geometry/so3.hpp"
#include "objslam/io/csv.hpp"
#include "objslam/sim/io_names.hpp"

namespace objslam::sim {
namespace {

std::vector<std::int64_t> frame_times(const Dataset& ds) {
  std::vector<std::int64_t> t(ds.frames.size());
  for (std::size_t i = 0; i < ds.frames.size(); ++i) t[i] = ds.frames[i].t_ns;
  return t;
}

/// Associates a trajectory with the frames (associate.py semantics).
template <typename SetFn>
void attach_trajectory(Dataset& ds, const std::vector<TimedPose>& traj, const LoadOptions& opt, SetFn set) {
  std::vector<std::int64_t> tt(traj.size());
  for (std::size_t j = 0; j < traj.size(); ++j) tt[j] = traj[j].t_ns;
  for (const auto& m : associate(frame_times(ds), tt, opt.max_diff_ns)) set(ds.frames[m.first], traj[m.second].pose);
}

void read_common(Dataset& ds, const std::string& dir, const LoadOptions& opt, Diagnostics& diag,
                 std::vector<DetectionRow>& dets, std::string& det_file) {
  det_file = join_path(dir, opt.detections);
  if (path_exists(det_file)) {
    DetectionReadOptions dopt;
    dopt.labels = opt.labels;
    read_detections_csv(det_file, dopt, dets, diag);
    ds.detections_read = dets.size();
  } else if (opt.require_detections) {
    diag.error(det_file, 0, "missing (detections are required; see docs/FORMATS.md)");
  }
  const std::string acc = join_path(dir, "accelerometer.txt");
  if (path_exists(acc)) read_tum_vec3(acc, ds.accelerometer, diag);
  const std::string obj = join_path(dir, "objects.csv");
  if (path_exists(obj)) read_objects_csv(obj, ds.objects, diag);
}

void load_tum(Dataset& ds, const std::string& dir, const LoadOptions& opt, Diagnostics& diag) {
  if (!resolve_camera(dir, opt.camera, ds.camera, diag)) return;
  std::vector<DetectionRow> dets;
  std::string det_file;
  read_common(ds, dir, opt, diag, dets, det_file);

  const std::string rgb_txt = join_path(dir, "rgb.txt");
  const std::string depth_txt = join_path(dir, "depth.txt");
  std::vector<TimedPath> rgb, depth;
  const bool have_rgb = path_exists(rgb_txt) && read_tum_list(rgb_txt, rgb, diag);
  const bool have_depth = path_exists(depth_txt) && read_tum_list(depth_txt, depth, diag);
  if (have_rgb) {
    add_rgb_frames(ds, dir, rgb);
  } else {
    add_detection_frames(ds, dets);
  }
  if (have_depth) attach_depth(ds, dir, depth, have_rgb ? rgb_txt : depth_txt, opt, diag);
  const std::string gt_txt = join_path(dir, "groundtruth.txt");
  if (path_exists(gt_txt) && read_tum_trajectory(gt_txt, ds.groundtruth, diag)) attach_groundtruth(ds, opt);
  const std::string odo_txt = join_path(dir, "odometry.txt");
  if (path_exists(odo_txt) && read_tum_trajectory(odo_txt, ds.odometry, diag)) attach_odometry(ds, opt);
  attach_detections(ds, det_file, dets, opt, diag);
  if (ds.frames.empty()) diag.error(dir, 0, "no frames: neither rgb.txt nor detections with timestamps");
}

bool parse_numbers_line(const std::string& s, std::vector<double>& v) {
  v.clear();
  for (const auto& f : split_ws(s)) {
    double x;
    if (!parse_double(f, x)) return false;
    v.push_back(x);
  }
  return true;
}

void load_rscan(Dataset& ds, const std::string& dir, const LoadOptions& opt, Diagnostics& diag) {
  ds.kind = Dataset::Kind::k3RScan;
  const std::string info = join_path(dir, "_info.txt");
  std::string text;
  if (!read_text_file(info, text, diag)) return;
  if (!parse_rscan_info(text, info, ds.camera, diag)) return;
  if (!opt.camera.empty()) {
    CameraModel c;
    if (!resolve_camera(dir, opt.camera, c, diag)) return;
    ds.camera = c;
  }
  std::vector<DetectionRow> dets;
  std::string det_file;
  read_common(ds, dir, opt, diag, dets, det_file);
  ds.has_images = true;
  const std::string suffix = ".color.jpg";
  for (const auto& name : list_files(dir, suffix)) {
    const std::string stem = name.substr(0, name.size() - suffix.size());  // frame-NNNNNN
    int n = -1;
    if (stem.compare(0, 6, "frame-") != 0 || !parse_int(stem.substr(6), n) || n < 0) {
      diag.warning(join_path(dir, name), 0, "not a frame-NNNNNN.color.jpg name; ignored");
      continue;
    }
    FrameRecord f;
    f.t_ns = static_cast<std::int64_t>(n) * opt.rscan_frame_period_ns;
    f.rgb = join_path(dir, name);
    const std::string dp = join_path(dir, stem + ".depth.pgm");
    if (path_exists(dp)) f.depth = dp;
    const std::string pp = join_path(dir, stem + ".pose.txt");
    std::string ptxt;
    if (path_exists(pp) && read_text_file(pp, ptxt, diag) && parse_rscan_pose(ptxt, pp, f.groundtruth, diag)) {
      f.has_groundtruth = true;
      ds.groundtruth.push_back({f.t_ns, f.groundtruth, 0});
    }
    ds.frames.push_back(std::move(f));
  }
  std::stable_sort(ds.frames.begin(), ds.frames.end(),
                   [](const FrameRecord& a, const FrameRecord& b) { return a.t_ns < b.t_ns; });
  std::stable_sort(ds.groundtruth.begin(), ds.groundtruth.end(),
                   [](const TimedPose& a, const TimedPose& b) { return a.t_ns < b.t_ns; });
  ds.monocular = std::none_of(ds.frames.begin(), ds.frames.end(), [](const FrameRecord& f) { return !f.depth.empty(); });
  attach_detections(ds, det_file, dets, opt, diag);
  if (ds.frames.empty()) diag.error(dir, 0, "3RScan folder without frame-NNNNNN.color.jpg images");
}

}  // namespace

void add_rgb_frames(Dataset& ds, const std::string& dir, const std::vector<TimedPath>& rgb) {
  ds.has_images = true;
  for (const auto& r : rgb) {
    FrameRecord f;
    f.t_ns = r.t_ns;
    f.rgb = join_path(dir, r.path);
    f.rgb_line = r.line;
    ds.frames.push_back(std::move(f));
  }
}

void add_detection_frames(Dataset& ds, const std::vector<DetectionRow>& dets) {
  std::vector<std::int64_t> t;
  for (const auto& d : dets) t.push_back(d.t_ns);
  std::sort(t.begin(), t.end());
  t.erase(std::unique(t.begin(), t.end()), t.end());
  for (auto x : t) {
    FrameRecord f;
    f.t_ns = x;
    ds.frames.push_back(std::move(f));
  }
}

void attach_depth(Dataset& ds, const std::string& dir, const std::vector<TimedPath>& depth,
                  const std::string& frames_file, const LoadOptions& opt, Diagnostics& diag) {
  std::vector<std::int64_t> td(depth.size());
  for (std::size_t j = 0; j < depth.size(); ++j) td[j] = depth[j].t_ns;
  const auto m = associate(frame_times(ds), td, opt.max_diff_ns);
  std::vector<char> has(ds.frames.size(), 0);
  for (const auto& p : m) {
    ds.frames[p.first].depth = join_path(dir, depth[p.second].path);
    has[p.first] = 1;
  }
  ds.monocular = m.empty();
  for (std::size_t i = 0; i < ds.frames.size(); ++i) {
    if (has[i]) continue;
    const auto& f = ds.frames[i];
    diag.warning(frames_file, f.rgb_line,
                 "frame " + format_timestamp(f.t_ns) + " has no depth image within " +
                     format_timestamp(opt.max_diff_ns) + " s; it runs without depth");
  }
}

void attach_groundtruth(Dataset& ds, const LoadOptions& opt) {
  attach_trajectory(ds, ds.groundtruth, opt, [](FrameRecord& f, const Pose& p) {
    f.has_groundtruth = true;
    f.groundtruth = p;
  });
}

void attach_odometry(Dataset& ds, const LoadOptions& opt) {
  attach_trajectory(ds, ds.odometry, opt, [](FrameRecord& f, const Pose& p) {
    f.has_odometry = true;
    f.odometry = p;
  });
}

void attach_detections(Dataset& ds, const std::string& file, const std::vector<DetectionRow>& dets,
                       const LoadOptions& opt, Diagnostics& diag) {
  const auto times = frame_times(ds);
  for (const auto& d : dets) {
    const long k = nearest_index(times, d.t_ns, opt.max_diff_ns);
    if (k < 0) {
      ++ds.detections_unmatched;
      diag.warning(file, d.line,
                   "no frame within " + format_timestamp(opt.max_diff_ns) + " s of timestamp " +
                       format_timestamp(d.t_ns) + "; detection dropped");
      continue;
    }
    ds.frames[static_cast<std::size_t>(k)].detections.push_back(d);
  }
}

bool parse_rscan_info(const std::string& text, const std::string& file, CameraModel& out, Diagnostics& diag) {
  std::map<std::string, std::pair<std::string, long>> kv;
  for (const auto& l : split_lines(text)) {
    if (is_blank_or_comment(l.text)) continue;
    const std::size_t eq = l.text.find('=');
    if (eq == std::string::npos) {
      diag.warning(file, l.number, "expected 'key = value'; line ignored");
      continue;
    }
    kv[trim(l.text.substr(0, eq))] = {trim(l.text.substr(eq + 1)), l.number};
  }
  auto need = [&](const char* key, std::size_t count, std::vector<double>& v) {
    auto it = kv.find(key);
    if (it == kv.end()) {
      diag.error(file, 0, std::string("missing ") + key);
      return false;
    }
    if (!parse_numbers_line(it->second.first, v) || v.size() != count) {
      diag.error(file, it->second.second,
                 std::string(key) + ": expected " + std::to_string(count) + " finite numbers");
      return false;
    }
    return true;
  };
  std::vector<double> cw, ch, dw, dh, shift, ck, dk;
  if (!need("m_colorWidth", 1, cw) || !need("m_colorHeight", 1, ch) || !need("m_calibrationColorIntrinsic", 16, ck) ||
      !need("m_depthShift", 1, shift))
    return false;
  CameraModel c;
  c.K.fx = ck[0], c.K.cx = ck[2], c.K.fy = ck[5], c.K.cy = ck[6];
  c.K.width = static_cast<int>(cw[0]);
  c.K.height = static_cast<int>(ch[0]);
  c.depth_scale = shift[0];
  if (kv.count("m_depthWidth") && kv.count("m_calibrationDepthIntrinsic")) {
    if (!need("m_depthWidth", 1, dw) || !need("m_depthHeight", 1, dh) || !need("m_calibrationDepthIntrinsic", 16, dk))
      return false;
    c.depth_K.fx = dk[0], c.depth_K.cx = dk[2], c.depth_K.fy = dk[5], c.depth_K.cy = dk[6];
    c.depth_K.width = static_cast<int>(dw[0]);
    c.depth_K.height = static_cast<int>(dh[0]);
  }
  if (!c.valid()) {
    diag.error(file, 0, "invalid intrinsics, image size or depth shift");
    return false;
  }
  c.source = file;
  out = c;
  return true;
}

bool parse_rscan_pose(const std::string& text, const std::string& file, Pose& out, Diagnostics& diag) {
  std::vector<double> all, row;
  for (const auto& l : split_lines(text)) {
    if (is_blank_or_comment(l.text)) continue;
    if (!parse_numbers_line(l.text, row) || row.size() != 4) {
      diag.warning(file, l.number, "expected 4 finite numbers; pose ignored");
      return false;
    }
    all.insert(all.end(), row.begin(), row.end());
  }
  if (all.size() != 16) {
    diag.warning(file, 0, "expected a 4x4 matrix; pose ignored");
    return false;
  }
  Mat3 R;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R(r, c) = all[static_cast<std::size_t>(4 * r + c)];
  if (std::abs(R.determinant() - 1.0) > 1e-3 || (R.transpose() * R - Mat3::Identity()).norm() > 1e-3) {
    diag.warning(file, 0, "rotation part is not orthonormal; pose ignored");
    return false;
  }
  out.R = so3::normalize(R);
  out.t = Vec3(all[3], all[7], all[11]);
  return true;
}

const FrameRecord* find_frame(const Dataset& ds, std::int64_t t_ns) {
  auto it = std::lower_bound(ds.frames.begin(), ds.frames.end(), t_ns,
                             [](const FrameRecord& f, std::int64_t t) { return f.t_ns < t; });
  if (it == ds.frames.end() || it->t_ns != t_ns) return nullptr;
  return &*it;
}

Dataset load_dataset(const std::string& dir, const LoadOptions& opt, Diagnostics& diag) {
  Dataset ds;
  ds.dir = dir;
  const std::size_t errors_before = diag.errors(), warnings_before = diag.warnings();
  if (!is_directory(dir)) {
    diag.error(dir, 0, "not a folder");
  } else if (path_exists(join_path(dir, "_info.txt"))) {
    load_rscan(ds, dir, opt, diag);
  } else {
    load_tum(ds, dir, opt, diag);
  }
  for (std::size_t i = 0; i < ds.frames.size(); ++i) ds.frames[i].index = i;
  ds.ok = diag.errors() == errors_before && (!opt.strict || diag.warnings() == warnings_before);
  return ds;
}

}  // namespace objslam::sim
