// Writing a synthetic scene as a TUM RGB-D style dataset folder
// (docs/FORMATS.md, docs/SYNTH.md). Text is printed at fixed precision so
// files are byte-identical for a seed.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "objslam/sim/pgm.hpp"
#include "objslam/sim/synth.hpp"

namespace objslam::sim::synth {

namespace {

constexpr std::uint64_t kDetectorStream = 5;

struct FileCloser {
  void operator()(std::FILE* f) const {
    if (f) std::fclose(f);
  }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}
std::string g17(double v) { return fmt("%.17g", v); }
std::string vec_str(const double* v, int n) {
  std::string s;
  for (int k = 0; k < n; ++k) s += (k ? "," : "") + g17(v[k]);
  return s;
}
std::string join(const std::vector<std::string>& l) {
  std::string s;
  for (std::size_t k = 0; k < l.size(); ++k) s += (k ? "," : "") + l[k];
  return s;
}

/// -0 prints as "-0.000"; adding +0.0 turns negative zero into +0.
inline double nz(double v) { return v + 0.0; }

void write_pose_line(std::FILE* f, double t, const Pose& T) {
  const Vec4 q = quat_wxyz(T.R);
  std::fprintf(f, "%s %.6f %.6f %.6f %.9f %.9f %.9f %.9f\n", stamp_str(t).c_str(), nz(T.t(0)), nz(T.t(1)), nz(T.t(2)),
               q(1), q(2), q(3), q(0));
}

/// The one PGM encoder (sim/pgm.hpp) with a plain write: a generated dataset is
/// written once and regenerated from its seed, so it skips the atomic
/// writer's per-file fsync (thousands of frames per scene).
bool write_pgm16(const std::string& path, const std::vector<std::uint16_t>& d, int w, int h) {
  const std::string bytes = encode_pgm16(w, h, d.data());
  File f(std::fopen(path.c_str(), "wb"));
  return f && std::fwrite(bytes.data(), 1, bytes.size(), f.get()) == bytes.size();
}

}  // namespace

std::string stamp_str(double t) { return fmt("%.6f", t); }

std::string scene_text(const Scene& sc) {
  const SceneSpec& s = sc.spec;
  std::string t;
  auto kv = [&t](const std::string& k, const std::string& v) { t += k + " = " + v + "\n"; };
  t += "# objslam synthetic scene (a .scene file: `objslam synth --scene scene.txt --seed " + std::to_string(sc.seed) +
       "` regenerates this dataset)\n";
  t += "# seed " + std::to_string(sc.seed) + "\n";
  kv("name", s.name);
  kv("frames", std::to_string(s.frames));
  kv("fps", g17(s.fps));
  kv("t0", g17(s.t0));
  kv("width", std::to_string(s.width));
  kv("height", std::to_string(s.height));
  const double k4[4] = {sc.K.fx, sc.K.fy, sc.K.cx, sc.K.cy};
  kv("intrinsics", vec_str(k4, 4));
  kv("depth_scale", g17(s.depth_scale));
  kv("room", vec_str(s.room.data(), 3));
  kv("desks", std::to_string(s.desks));
  kv("desk_objects", std::to_string(s.desk_objects));
  kv("floor_objects", std::to_string(s.floor_objects));
  if (!s.desk_classes.empty()) kv("desk_classes", join(s.desk_classes));
  if (!s.floor_classes.empty()) kv("floor_classes", join(s.floor_classes));
  kv("size_jitter", g17(s.size_jitter));
  kv("box_fraction", g17(s.box_fraction));
  kv("desks_as_boxes", s.desks_as_boxes ? "true" : "false");
  kv("random_objects", "false");
  kv("trajectory", s.trajectory == TrajectoryKind::kWalk    ? "walk"
                   : s.trajectory == TrajectoryKind::kOrbit ? "orbit"
                                                            : "tum:" + s.tum_path);
  kv("speed", g17(s.speed));
  kv("shake", g17(s.shake));
  kv("orbit_radius", g17(s.orbit_radius));
  kv("orbit_height", g17(s.orbit_height));
  kv("orbit_sweep", g17(s.orbit_sweep));
  kv("look_dwell", g17(s.look_dwell));
  kv("depth_noise", g17(s.depth_noise));
  kv("depth_min", g17(s.depth_min));
  kv("depth_max", g17(s.depth_max));
  kv("odo_trans_noise", g17(s.odo_trans_noise));
  kv("odo_rot_noise", g17(s.odo_rot_noise));
  kv("odo_floor_trans", g17(s.odo_floor_trans));
  kv("odo_floor_rot", g17(s.odo_floor_rot));
  kv("odo_yaw_bias", g17(s.odo_yaw_bias));
  kv("accel_noise", g17(s.accel_noise));
  kv("det_pixel_noise", g17(s.det_pixel_noise));
  kv("det_rel_noise", g17(s.det_rel_noise));
  kv("det_miss", g17(s.det_miss));
  kv("det_miss_occluded", g17(s.det_miss_occluded));
  kv("det_min_pixels", g17(s.det_min_pixels));
  kv("det_confusion", g17(s.det_confusion));
  kv("det_false_positive", g17(s.det_false_positive));
  t += "# objects (instance order): d = full extents, R = world<-object (row-major, exact); dropped=1: planned\n"
       "# around, not placed (the camera passes through it)\n";
  int instance = 0;
  for (const auto& o : sc.planned.empty() ? sc.objects : sc.planned) {
    const Vec3 d = 2.0 * o.half;
    double r9[9];
    for (int i = 0; i < 9; ++i) r9[i] = o.R(i / 3, i % 3) + 0.0;
    t += "object label=\"" + o.label + "\" shape=" + (o.shape == Shape::kBox ? "box" : "ellipsoid") +
         " c=" + vec_str(o.c.data(), 3) + " d=" + vec_str(d.data(), 3) + " R=" + vec_str(r9, 9) +
         " colour=" + vec_str(o.colour.data(), 3) + " tex=" + g17(o.tex_scale) + "," + std::to_string(o.tex_seed) +
         (o.dropped ? " dropped=1   # dropped\n" : "   # instance " + std::to_string(++instance) + "\n");
  }
  return t;
}

bool write_dataset(const Scene& sc, const std::string& dir, const WriteOptions& opt, Diagnostics& diag) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (opt.images) {
    fs::create_directories(dir + "/rgb", ec);
    fs::create_directories(dir + "/depth", ec);
  }
  if (ec) {
    diag.error(dir, 0, "cannot create directory: " + ec.message());
    return false;
  }
  auto open = [&](const std::string& name) {
    File f(std::fopen((dir + "/" + name).c_str(), "w"));
    if (!f) diag.error(dir + "/" + name, 0, "cannot write");
    return f;
  };
  const std::string tag = "# synthetic scene '" + sc.spec.name + "' seed " + std::to_string(sc.seed) + "\n";
  File gt = open("groundtruth.txt"), odo = open("odometry.txt"), acc = open("accelerometer.txt"),
       cam = open("camera.csv"), det = open("detections.csv"), obj = open("objects.csv"), st = open("scene.txt");
  File rgbl, depl;
  if (opt.images) {
    rgbl = open("rgb.txt");
    depl = open("depth.txt");
  }
  if (!gt || !odo || !acc || !cam || !det || !obj || !st || (opt.images && (!rgbl || !depl))) return false;

  std::fprintf(gt.get(), "# ground truth trajectory\n%s# timestamp tx ty tz qx qy qz qw\n", tag.c_str());
  std::fprintf(odo.get(), "# odometry (ground truth with integrated relative-motion noise)\n%s# timestamp tx ty tz qx qy qz qw\n", tag.c_str());
  std::fprintf(acc.get(), "# accelerometer data (specific force of gravity in the camera frame, m/s^2)\n%s# timestamp ax ay az\n", tag.c_str());
  std::fprintf(cam.get(), "fx,fy,cx,cy,width,height,depth_scale\n%.6f,%.6f,%.6f,%.6f,%d,%d,%.6f\n", sc.K.fx, sc.K.fy,
               sc.K.cx, sc.K.cy, sc.K.width, sc.K.height, sc.spec.depth_scale);
  std::fprintf(det.get(), "timestamp,label,score,xmin,ymin,xmax,ymax,instance\n");
  std::fprintf(obj.get(), "instance,label,cx,cy,cz,dx,dy,dz,qw,qx,qy,qz\n");
  for (const auto& o : sc.objects) {
    const Vec4 q = quat_wxyz(o.R);
    std::fprintf(obj.get(), "%d,%s,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.9f,%.9f,%.9f,%.9f\n", o.instance, o.label.c_str(),
                 nz(o.c(0)), nz(o.c(1)), nz(o.c(2)), 2 * o.half(0), 2 * o.half(1), 2 * o.half(2), q(0), q(1), q(2), q(3));
  }
  const std::string txt = scene_text(sc);
  std::fputs(txt.c_str(), st.get());
  if (opt.images) {
    std::fprintf(rgbl.get(), "# color images\n%s# timestamp filename\n", tag.c_str());
    std::fprintf(depl.get(), "# depth maps\n%s# timestamp filename\n", tag.c_str());
  }

  Rng det_rng(stream_seed(sc.seed, kDetectorStream));
  Frame frame;
  for (std::size_t i = 0; i < sc.gt.size(); ++i) {
    const std::string ts = stamp_str(sc.stamps[i]);
    write_pose_line(gt.get(), sc.stamps[i], sc.gt[i]);
    write_pose_line(odo.get(), sc.stamps[i], sc.odometry[i]);
    std::fprintf(acc.get(), "%s %.6f %.6f %.6f\n", ts.c_str(), nz(sc.accel[i](0)), nz(sc.accel[i](1)),
                 nz(sc.accel[i](2)));
    render(sc, sc.gt[i], &frame, opt.images);
    for (const auto& d : detect(sc, frame, &det_rng))
      std::fprintf(det.get(), "%s,%s,%.4f,%.2f,%.2f,%.2f,%.2f,%d\n", ts.c_str(), d.label.c_str(), d.score,
                   nz(d.box(0)), nz(d.box(1)), nz(d.box(2)), nz(d.box(3)), d.instance);
    if (!opt.images) continue;
    const std::string rgb_rel = "rgb/" + ts + ".png";
    const std::string dep_rel = "depth/" + ts + (opt.depth_pgm ? ".pgm" : ".png");
    cv::Mat rgb(frame.height, frame.width, CV_8UC3);
    for (int v = 0; v < frame.height; ++v)
      for (int u = 0; u < frame.width; ++u) {
        const std::uint8_t* p = &frame.rgb[(static_cast<std::size_t>(v) * frame.width + u) * 3];
        rgb.at<cv::Vec3b>(v, u) = cv::Vec3b(p[2], p[1], p[0]);  // OpenCV stores BGR
      }
    if (!cv::imwrite(dir + "/" + rgb_rel, rgb)) {
      diag.error(dir + "/" + rgb_rel, 0, "cannot write image");
      return false;
    }
    std::vector<std::uint16_t> raw = depth_raw(sc, frame, i);
    bool ok;
    if (opt.depth_pgm) {
      ok = write_pgm16(dir + "/" + dep_rel, raw, frame.width, frame.height);
    } else {
      cv::Mat d(frame.height, frame.width, CV_16UC1, raw.data());
      ok = cv::imwrite(dir + "/" + dep_rel, d);
    }
    if (!ok) {
      diag.error(dir + "/" + dep_rel, 0, "cannot write depth image");
      return false;
    }
    std::fprintf(rgbl.get(), "%s %s\n", ts.c_str(), rgb_rel.c_str());
    std::fprintf(depl.get(), "%s %s\n", ts.c_str(), dep_rel.c_str());
  }
  return true;
}

}  // namespace objslam::sim::synth
