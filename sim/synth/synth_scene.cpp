// Scene construction of the synthetic generator: class table, named scenes,
// .scene files, object layout, camera trajectories, odometry and IMU streams.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <Eigen/Geometry>

#include "objslam/core/frontend/priors.hpp"
#include "objslam/io/tum.hpp"
#include "objslam/sim/synth.hpp"
#include "objslam/sim/synth_detmath.hpp"

namespace objslam::sim::synth {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Independent random streams (so that, e.g., --no-images or a changed
// detector setting never changes the trajectory).
enum Stream : std::uint64_t { kLayout = 1, kTrajectory = 2, kOdometry = 3, kAccel = 4 };

Mat3 quat_to_R(double w, double x, double y, double z) {
  const double n = std::sqrt(w * w + x * x + y * y + z * z);
  if (!(n > 0)) return Mat3::Identity();
  w /= n, x /= n, y /= n, z /= n;
  Mat3 R;
  R << 1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
      2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
      2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y);
  return R;
}

/// Camera rotation looking from p at target, world z up (x right, y down).
Mat3 look_at(const Vec3& p, const Vec3& target) {
  Vec3 f = target - p;
  if (dm::norm(f) < 1e-9) f = Vec3(1, 0, 0);
  f.normalize();
  f = dm::unit(f);
  Vec3 r = dm::cross(f, Vec3(0, 0, 1));
  if (dm::norm(r) < 1e-6) r = Vec3(1, 0, 0);
  r = dm::unit(r);
  r.normalize();
  const Vec3 d = dm::cross(f, r);
  Mat3 R;
  R.col(0) = r;
  R.col(1) = d;
  R.col(2) = f;
  return R;
}

/// Half extent of an oriented object along world z.
double vertical_half(Shape shape, const Mat3& R, const Vec3& half) {
  if (shape == Shape::kBox)
    return std::fabs(R(2, 0)) * half(0) + std::fabs(R(2, 1)) * half(1) + std::fabs(R(2, 2)) * half(2);
  const double a = R(2, 0) * half(0), b = R(2, 1) * half(1), c = R(2, 2) * half(2);
  return std::sqrt(a * a + b * b + c * c);
}
/// Radius of the object's footprint (a circle bounding its xy extent).
double footprint_radius(const Object& o) {
  double rx, ry;
  if (o.shape == Shape::kBox) {
    rx = std::fabs(o.R(0, 0)) * o.half(0) + std::fabs(o.R(0, 1)) * o.half(1) + std::fabs(o.R(0, 2)) * o.half(2);
    ry = std::fabs(o.R(1, 0)) * o.half(0) + std::fabs(o.R(1, 1)) * o.half(1) + std::fabs(o.R(1, 2)) * o.half(2);
  } else {
    const Vec3 a = o.R.row(0).transpose().cwiseProduct(o.half), b = o.R.row(1).transpose().cwiseProduct(o.half);
    rx = dm::norm(a);
    ry = dm::norm(b);
  }
  return std::sqrt(rx * rx + ry * ry);
}
double bounding_radius(const Object& o) {
  return o.shape == Shape::kBox ? dm::norm(o.half) : o.half.maxCoeff();
}

std::string trim(const std::string& s) {
  std::size_t a = 0, b = s.size();
  while (a < b && (s[a] == ' ' || s[a] == '\t' || s[a] == '\r')) ++a;
  while (b > a && (s[b - 1] == ' ' || s[b - 1] == '\t' || s[b - 1] == '\r')) --b;
  return s.substr(a, b - a);
}

bool parse_double(const std::string& s, double* v) {
  if (s.empty()) return false;
  char* end = nullptr;
  const double d = std::strtod(s.c_str(), &end);
  if (end == s.c_str() || *end != 0 || !std::isfinite(d)) return false;
  *v = d;
  return true;
}
bool parse_int(const std::string& s, int* v) {
  double d;
  if (!parse_double(s, &d) || d != std::floor(d) || std::fabs(d) > 1e9) return false;
  *v = static_cast<int>(d);
  return true;
}
bool parse_vec(const std::string& s, int n, double* out) {
  std::stringstream ss(s);
  std::string item;
  int k = 0;
  while (std::getline(ss, item, ',')) {
    if (k >= n || !parse_double(trim(item), &out[k])) return false;
    ++k;
  }
  return k == n;
}
std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    item = trim(item);
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

// Desk-top and floor class sets (defaults).
const std::vector<std::string> kDeskClasses = {"tv", "laptop", "keyboard", "mouse", "cup", "bottle", "book",
                                               "teddy bear", "cell phone", "potted plant", "cup", "book"};
const std::vector<std::string> kFloorClasses = {"chair", "chair", "couch", "potted plant", "suitcase",
                                                "refrigerator", "chair", "bed"};

/// Three uniform draws in a fixed order. (Never put several rng calls in
/// one expression such as Vec3(rng.uniform(), rng.uniform(), ...): the order
/// of evaluation of function arguments is unspecified and does differ
/// between x86-64 and aarch64 builds.) lo == hi gives lo without a draw.
Vec3 draw3(Rng& rng, double lo0, double hi0, double lo1, double hi1, double lo2, double hi2) {
  const double a = lo0 == hi0 ? lo0 : rng.uniform(lo0, hi0);
  const double b = lo1 == hi1 ? lo1 : rng.uniform(lo1, hi1);
  const double c = lo2 == hi2 ? lo2 : rng.uniform(lo2, hi2);
  return Vec3(a, b, c);
}

Vec3 class_colour(Rng& rng) {
  // Saturated but not extreme albedos, distinct per object.
  return draw3(rng, 0.15, 0.95, 0.15, 0.95, 0.15, 0.95);
}

}  // namespace

std::uint64_t stream_seed(std::uint64_t seed, std::uint64_t stream) {
  // splitmix64 of (seed, stream): well-mixed, platform independent.
  std::uint64_t z = seed * 0x9E3779B97F4A7C15ull + stream * 0xBF58476D1CE4E5B9ull + 0x94D049BB133111EBull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// ---------------------------------------------------------------------------
// Classes
// ---------------------------------------------------------------------------
const std::vector<ClassInfo>& class_table() {
  // The classes the generator places, where they go, and fallback sizes
  // (full extents, metres; orientation as the priors' code: 0 vertical,
  // 1 horizontal, 2 uncertain). Sizes and orientation codes are replaced by
  // the shipped COCO-80 priors table (core/frontend/priors.hpp) for every
  // class it has, so generated sizes are "around the class priors".
  static const std::vector<ClassInfo> t = [] {
    std::vector<ClassInfo> v = {
        {"chair", 0.55, 0.55, 0.90, 0, false},       {"couch", 1.90, 0.90, 0.85, 1, false},
        {"bed", 2.00, 1.50, 0.60, 1, false},         {"dining table", 1.40, 0.80, 0.75, 1, false},
        {"refrigerator", 0.70, 0.70, 1.80, 0, false}, {"suitcase", 0.45, 0.25, 0.65, 2, false},
        {"potted plant", 0.35, 0.35, 0.60, 0, false}, {"tv", 0.60, 0.12, 0.45, 0, true},
        {"laptop", 0.34, 0.25, 0.22, 1, true},       {"keyboard", 0.45, 0.15, 0.03, 1, true},
        {"mouse", 0.10, 0.06, 0.04, 1, true},        {"cup", 0.08, 0.08, 0.10, 0, true},
        {"bottle", 0.07, 0.07, 0.25, 0, true},       {"book", 0.22, 0.16, 0.04, 1, true},
        {"teddy bear", 0.30, 0.25, 0.35, 2, true},   {"cell phone", 0.14, 0.07, 0.01, 1, true},
    };
    const PriorsTable& pt = PriorsTable::builtin_coco80();
    for (auto& c : v) {
      const ClassPrior* p = pt.find(c.label.c_str());
      if (!p) continue;
      c.length = p->length, c.width = p->width, c.height = p->height;
      c.orientation = p->orientation;
    }
    return v;
  }();
  return t;
}

const ClassInfo* find_class(const std::string& label) {
  for (const auto& c : class_table())
    if (c.label == label) return &c;
  return nullptr;
}

std::vector<std::string> confusable(const std::string& label) {
  static const char* const pairs[][2] = {
      {"chair", "couch"},  {"cup", "bottle"},        {"laptop", "tv"},   {"keyboard", "laptop"},
      {"mouse", "cell phone"}, {"book", "cell phone"}, {"bed", "couch"}, {"suitcase", "refrigerator"},
      {"teddy bear", "potted plant"}, {"chair", "dining table"},
  };
  std::vector<std::string> out;
  for (const auto& p : pairs) {
    if (label == p[0]) out.push_back(p[1]);
    if (label == p[1]) out.push_back(p[0]);
  }
  return out;
}

// ---------------------------------------------------------------------------
// Named scenes and settings
// ---------------------------------------------------------------------------
namespace {

/// A named scene: the settings of a .scene file (apply_setting, "key=value"
/// separated by ';') over the defaults of SceneSpec.
struct NamedScene {
  const char* name;
  const char* settings;
};

const NamedScene kNamedScenes[] = {
    // the defaults with one desk of 10 objects, 7 around, a hand-held walk of 300 frames
    {"office", "desk_objects=10; floor_objects=7"},
    {"fr1-like", "room=5.0,4.5,2.7; desk_objects=14; floor_objects=3; "
                 "desk_classes=keyboard,mouse,cup,bottle,book,cell phone,laptop,tv,teddy bear; speed=0.6; "
                 "shake=0.012; look_dwell=1.2; odo_trans_noise=0.04; odo_rot_noise=0.04"},
    // 21 + 6 + 2 desks = 29 objects
    {"fr2-like", "room=6.0,6.0,2.8; desks=2; desk_objects=21; floor_objects=6; frames=600; trajectory=orbit; "
                 "orbit_radius=1.9; orbit_height=1.45; speed=0.2; shake=0.002"},
    // 12 + 6 + 2 desks = 20
    {"fr3-like", "room=8.0,7.0,2.8; desks=2; desk_objects=12; floor_objects=6; frames=900; trajectory=orbit; "
                 "orbit_radius=2.6; orbit_height=1.35; speed=0.35"},
    // 8 + 17 + 2 desks = 27 asked, ~25 placed
    {"3rscan-like", "room=8.0,6.5,2.7; desks=2; desk_objects=8; floor_objects=17; "
                    "floor_classes=chair,couch,bed,potted plant,suitcase,refrigerator,chair,chair; frames=40; "
                    "fps=1.0; speed=0.5; look_dwell=1.0; shake=0.0; odo_trans_noise=0.05; odo_rot_noise=0.05"},
    {"tiny", "room=4.0,4.0,2.5; width=160; height=120; frames=30; desks=1; desk_objects=2; floor_objects=1; "
             "desk_classes=laptop,cup,bottle,tv; floor_classes=chair; trajectory=orbit; orbit_radius=1.6; "
             "orbit_sweep=1.2; speed=0.3; det_false_positive=0.05"},
};

}  // namespace

std::vector<std::string> scene_names() {
  std::vector<std::string> names;
  for (const NamedScene& n : kNamedScenes) names.push_back(n.name);
  return names;
}

bool named_scene(const std::string& name, SceneSpec* out) {
  for (const NamedScene& n : kNamedScenes) {
    if (name != n.name) continue;
    SceneSpec s;
    s.name = name;
    std::stringstream ss(n.settings);
    std::string item, err;
    while (std::getline(ss, item, ';')) {
      const std::size_t eq = item.find('=');
      if (eq == std::string::npos || !apply_setting(&s, trim(item.substr(0, eq)), trim(item.substr(eq + 1)), &err))
        return false;  // a broken table entry (the suites generate every named scene)
    }
    *out = s;
    return true;
  }
  return false;
}

bool apply_setting(SceneSpec* s, const std::string& key, const std::string& value, std::string* err) {
  auto num = [&](double* dst) {
    if (!parse_double(value, dst)) {
      *err = "'" + key + "' needs a number, got '" + value + "'";
      return false;
    }
    return true;
  };
  auto integer = [&](int* dst, int lo, int hi) {
    if (!parse_int(value, dst) || *dst < lo || *dst > hi) {
      *err = "'" + key + "' needs an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got '" + value + "'";
      return false;
    }
    return true;
  };
  auto boolean = [&](bool* dst) {
    if (value == "1" || value == "true" || value == "yes") *dst = true;
    else if (value == "0" || value == "false" || value == "no") *dst = false;
    else {
      *err = "'" + key + "' needs true/false, got '" + value + "'";
      return false;
    }
    return true;
  };
  double d = 0;
  if (key == "name") { s->name = value; return true; }
  if (key == "frames") return integer(&s->frames, 1, 1000000);
  if (key == "width") return integer(&s->width, 8, 8192);
  if (key == "height") return integer(&s->height, 8, 8192);
  if (key == "fps") { if (!num(&s->fps)) return false; if (s->fps <= 0) { *err = "fps must be > 0"; return false; } return true; }
  if (key == "t0") return num(&s->t0);
  if (key == "intrinsics") {
    double v[4];
    if (!parse_vec(value, 4, v) || v[0] <= 0 || v[1] <= 0) { *err = "intrinsics = fx,fy,cx,cy"; return false; }
    s->fx = v[0], s->fy = v[1], s->cx = v[2], s->cy = v[3];
    s->intrinsics_set = true;
    return true;
  }
  if (key == "depth_scale") { if (!num(&s->depth_scale)) return false; if (s->depth_scale <= 0) { *err = "depth_scale must be > 0"; return false; } return true; }
  if (key == "room") {
    double v[3];
    if (!parse_vec(value, 3, v) || v[0] < 1 || v[1] < 1 || v[2] < 1.5) { *err = "room = x,y,height (>= 1,1,1.5 m)"; return false; }
    s->room = Vec3(v[0], v[1], v[2]);
    return true;
  }
  if (key == "desks") return integer(&s->desks, 0, 8);
  if (key == "desk_objects") return integer(&s->desk_objects, 0, 200);
  if (key == "floor_objects") return integer(&s->floor_objects, 0, 200);
  if (key == "desk_classes" || key == "floor_classes") {
    auto list = split_list(value);
    for (const auto& l : list)
      if (!find_class(l)) { *err = "unknown class '" + l + "'"; return false; }
    (key == "desk_classes" ? s->desk_classes : s->floor_classes) = list;
    return true;
  }
  if (key == "size_jitter") return num(&s->size_jitter);
  if (key == "box_fraction") return num(&s->box_fraction);
  if (key == "desks_as_boxes") return boolean(&s->desks_as_boxes);
  if (key == "random_objects") return boolean(&s->random_objects);
  if (key == "trajectory") {
    if (value == "walk") s->trajectory = TrajectoryKind::kWalk;
    else if (value == "orbit") s->trajectory = TrajectoryKind::kOrbit;
    else if (value.rfind("tum:", 0) == 0 && value.size() > 4) {
      s->trajectory = TrajectoryKind::kTum;
      s->tum_path = value.substr(4);
    } else {
      *err = "trajectory = walk | orbit | tum:PATH, got '" + value + "'";
      return false;
    }
    return true;
  }
  if (key == "speed") return num(&s->speed);
  if (key == "shake") return num(&s->shake);
  if (key == "orbit_radius") return num(&s->orbit_radius);
  if (key == "orbit_height") return num(&s->orbit_height);
  if (key == "orbit_sweep") return num(&s->orbit_sweep);
  if (key == "look_dwell") { if (!num(&s->look_dwell)) return false; if (s->look_dwell <= 0) { *err = "look_dwell must be > 0"; return false; } return true; }
  if (key == "depth_noise") return num(&s->depth_noise);
  if (key == "depth_min") return num(&s->depth_min);
  if (key == "depth_max") return num(&s->depth_max);
  if (key == "odo_trans_noise") return num(&s->odo_trans_noise);
  if (key == "odo_rot_noise") return num(&s->odo_rot_noise);
  if (key == "odo_floor_trans") return num(&s->odo_floor_trans);
  if (key == "odo_floor_rot") return num(&s->odo_floor_rot);
  if (key == "odo_yaw_bias") return num(&s->odo_yaw_bias);
  if (key == "accel_noise") return num(&s->accel_noise);
  if (key == "det_pixel_noise") return num(&s->det_pixel_noise);
  if (key == "det_rel_noise") return num(&s->det_rel_noise);
  if (key == "det_miss") return num(&s->det_miss);
  if (key == "det_miss_occluded") return num(&s->det_miss_occluded);
  if (key == "det_min_pixels") return num(&s->det_min_pixels);
  if (key == "det_confusion") return num(&s->det_confusion);
  if (key == "det_false_positive") return num(&s->det_false_positive);
  (void)d;
  *err = "unknown setting '" + key + "'";
  return false;
}

namespace {
// Tokens of an `object` line: key=value, values may be "quoted".
bool tokenize(const std::string& line, std::vector<std::pair<std::string, std::string>>* kv, std::string* err) {
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    if (i >= line.size()) break;
    const std::size_t eq = line.find('=', i);
    if (eq == std::string::npos) {
      *err = "expected key=value near '" + line.substr(i) + "'";
      return false;
    }
    std::string key = trim(line.substr(i, eq - i));
    i = eq + 1;
    std::string val;
    if (i < line.size() && line[i] == '"') {
      const std::size_t q = line.find('"', i + 1);
      if (q == std::string::npos) {
        *err = "unterminated quote";
        return false;
      }
      val = line.substr(i + 1, q - i - 1);
      i = q + 1;
    } else {
      std::size_t j = i;
      while (j < line.size() && line[j] != ' ' && line[j] != '\t') ++j;
      val = line.substr(i, j - i);
      i = j;
    }
    kv->push_back({key, val});
  }
  return true;
}

bool parse_object(const std::string& rest, Object* o, std::string* err) {
  std::vector<std::pair<std::string, std::string>> kv;
  if (!tokenize(rest, &kv, err)) return false;
  bool have_label = false, have_c = false, have_d = false;
  double yaw_deg = 0;
  bool have_q = false, have_R = false;
  Vec4 q(1, 0, 0, 0);
  Mat3 Rm = Mat3::Identity();
  for (const auto& [k, v] : kv) {
    double a[4];
    if (k == "label") {
      o->label = v;
      have_label = !v.empty();
    } else if (k == "shape") {
      if (v == "ellipsoid") o->shape = Shape::kEllipsoid;
      else if (v == "box") o->shape = Shape::kBox;
      else { *err = "shape = ellipsoid | box, got '" + v + "'"; return false; }
    } else if (k == "c") {
      if (!parse_vec(v, 3, a)) { *err = "c = x,y,z"; return false; }
      o->c = Vec3(a[0], a[1], a[2]);
      have_c = true;
    } else if (k == "d") {
      if (!parse_vec(v, 3, a) || !(a[0] > 0 && a[1] > 0 && a[2] > 0)) { *err = "d = dx,dy,dz (full extents > 0)"; return false; }
      o->half = 0.5 * Vec3(a[0], a[1], a[2]);
      have_d = true;
    } else if (k == "q") {
      if (!parse_vec(v, 4, a)) { *err = "q = qw,qx,qy,qz"; return false; }
      q = Vec4(a[0], a[1], a[2], a[3]);
      if (!(q.norm() > 1e-9)) { *err = "q must be non-zero"; return false; }
      have_q = true;
    } else if (k == "R") {
      double m[9];
      if (!parse_vec(v, 9, m)) { *err = "R = r00,r01,...,r22 (row-major)"; return false; }
      for (int i = 0; i < 9; ++i) Rm(i / 3, i % 3) = m[i];
      if ((dm::mul(Rm, Mat3(Rm.transpose())) - Mat3::Identity()).cwiseAbs().maxCoeff() > 1e-6 || Rm.determinant() < 0) {
        *err = "R is not a rotation";
        return false;
      }
      have_R = true;
    } else if (k == "yaw") {
      if (!parse_double(v, &yaw_deg)) { *err = "yaw = degrees"; return false; }
    } else if (k == "colour" || k == "color") {
      if (!parse_vec(v, 3, a)) { *err = "colour = r,g,b in [0,1]"; return false; }
      o->colour = Vec3(a[0], a[1], a[2]).cwiseMax(0.0).cwiseMin(1.0);
    } else if (k == "dropped") {
      if (v != "0" && v != "1") { *err = "dropped = 0 | 1"; return false; }
      o->dropped = v == "1";
    } else if (k == "tex") {
      if (!parse_vec(v, 2, a) || !(a[0] > 0) || a[1] < 0 || a[1] > 4294967295.0) { *err = "tex = cell_size,seed"; return false; }
      o->tex_scale = a[0];
      o->tex_seed = static_cast<std::uint32_t>(a[1]);
    } else {
      *err = "unknown object key '" + k + "'";
      return false;
    }
  }
  if (!have_label || !have_c || !have_d) {
    *err = "object needs label=, c= and d=";
    return false;
  }
  o->R = have_R ? Rm : have_q ? quat_to_R(q(0), q(1), q(2), q(3)) : det_rot_z(yaw_deg * (kPi / 180.0));
  return true;
}
}  // namespace

bool parse_scene_file(const std::string& path, SceneSpec* out, Diagnostics& diag) {
  std::ifstream f(path);
  if (!f) {
    diag.error(path, 0, "cannot open scene file");
    return false;
  }
  SceneSpec s = *out;
  std::string line;
  long ln = 0;
  const std::size_t errors_before = diag.errors();
  while (std::getline(f, line)) {
    ++ln;
    // '#' starts a comment unless inside "quotes".
    bool quoted = false;
    for (std::size_t i = 0; i < line.size(); ++i) {
      if (line[i] == '"') quoted = !quoted;
      if (line[i] == '#' && !quoted) {
        line.resize(i);
        break;
      }
    }
    line = trim(line);
    if (line.empty()) continue;
    std::string err;
    if (line.rfind("object ", 0) == 0 || line.rfind("object\t", 0) == 0) {
      Object o;
      if (!parse_object(line.substr(7), &o, &err)) {
        diag.error(path, ln, err);
        continue;
      }
      if (!find_class(o.label)) diag.warning(path, ln, "class '" + o.label + "' is not in the generator's class table");
      o.instance = static_cast<int>(s.fixed_objects.size()) + 1;
      if (o.tex_seed == 1) o.tex_seed = static_cast<std::uint32_t>(1000 + o.instance);
      s.fixed_objects.push_back(o);
      continue;
    }
    const std::size_t eq = line.find('=');
    if (eq == std::string::npos) {
      diag.error(path, ln, "expected 'key = value' or 'object ...'");
      continue;
    }
    const std::string key = trim(line.substr(0, eq));
    std::string value = trim(line.substr(eq + 1));
    if (value.size() >= 2 && value.front() == '"' && value.back() == '"') value = value.substr(1, value.size() - 2);
    if (key == "scene") {  // start from a named scene
      SceneSpec base;
      if (!named_scene(value, &base)) {
        diag.error(path, ln, "unknown scene '" + value + "'");
        continue;
      }
      base.fixed_objects = s.fixed_objects;
      s = base;
      continue;
    }
    if (!apply_setting(&s, key, value, &err)) diag.error(path, ln, err);
  }
  if (diag.errors() != errors_before) return false;
  *out = s;
  return true;
}

// ---------------------------------------------------------------------------
// Layout
// ---------------------------------------------------------------------------
namespace {

std::vector<std::size_t> shuffled(std::size_t n, Rng& rng) {
  std::vector<std::size_t> v(n);
  for (std::size_t k = 0; k < n; ++k) v[k] = k;
  for (std::size_t k = n; k > 1; --k) std::swap(v[k - 1], v[static_cast<std::size_t>(rng.below(static_cast<int>(k)))]);
  return v;
}

struct Placed {
  Vec3 c;
  double r;
};

bool overlaps(const std::vector<Placed>& placed, const Vec3& c, double r, double gap) {
  for (const auto& p : placed) {
    const double dx = p.c(0) - c(0), dy = p.c(1) - c(1);
    if (std::sqrt(dx * dx + dy * dy) < p.r + r + gap) return true;
  }
  return false;
}

/// An object of class ci with sampled size/orientation, resting (lowest
/// point) at height z_support, footprint centred at xy (set later).
Object sample_object(const ClassInfo& ci, const SceneSpec& spec, Rng& rng, bool force_upright) {
  Object o;
  o.label = ci.label;
  const double j = spec.size_jitter;
  o.half = 0.5 * Vec3(ci.length, ci.width, ci.height).cwiseProduct(draw3(rng, 1 - j, 1 + j, 1 - j, 1 + j, 1 - j, 1 + j));
  o.shape = rng.chance(spec.box_fraction) ? Shape::kBox : Shape::kEllipsoid;
  const Mat3 Rz = det_rot_z(rng.uniform(-kPi, kPi));
  // Orientation by class: mostly upright with a random yaw; uncertain
  // classes sometimes lie on a side or are tilted; tall small desk objects
  // (bottles, cups) occasionally lie down.
  Mat3 R = Rz;
  if (!force_upright) {
    const bool tall_small = ci.on_desk && ci.height > ci.length;
    const double p_lie = ci.orientation == 2 ? 0.25 : (tall_small ? 0.12 : 0.0);
    const double p_tilt = ci.orientation == 2 ? 0.15 : 0.0;
    const double u = rng.uniform();
    if (u < p_lie) {
      R = dm::mul(Rz, det_exp(Vec3(kPi / 2, 0, 0)));  // the height axis becomes horizontal
    } else if (u < p_lie + p_tilt) {
      R = dm::mul(Rz, det_exp(draw3(rng, -0.5, 0.5, -0.5, 0.5, 0, 0)));
    }
  }
  o.R = R;
  o.colour = class_colour(rng);
  o.tex_scale = std::max(0.01, std::min(0.12, 0.12 * o.half.minCoeff() + 0.01)) * rng.uniform(0.7, 1.3);
  o.tex_seed = static_cast<std::uint32_t>(rng.raw() & 0xffffffffu);
  return o;
}

void layout(const SceneSpec& spec, const Vec3& room, Rng& rng, std::vector<Object>* objs) {
  const Vec3 centre(room(0) / 2, room(1) / 2, 0);
  std::vector<Placed> floor_placed;
  std::vector<Object> desks;
  // Desks: "dining table" boxes near the room centre, in a row.
  const ClassInfo* table = find_class("dining table");
  for (int k = 0; k < spec.desks; ++k) {
    Object d = sample_object(*table, spec, rng, true);
    if (spec.desks_as_boxes) d.shape = Shape::kBox;
    // axis-aligned or turned 90 degrees: desks in an office are.
    d.R = det_rot_z(rng.chance(0.5) ? 0.0 : kPi / 2);
    const double r = footprint_radius(d);
    bool ok = false;
    for (int attempt = 0; attempt < 200 && !ok; ++attempt) {
      const double spread = 0.6 + 0.25 * attempt / 50.0;
      Vec3 c = centre + draw3(rng, -spread, spread, -spread, spread, 0, 0);
      if (spec.desks > 1) c(0) += (k - 0.5 * (spec.desks - 1)) * 1.6;
      c(2) = vertical_half(d.shape, d.R, d.half);
      if (c(0) - r < 0.5 || c(0) + r > room(0) - 0.5 || c(1) - r < 0.5 || c(1) + r > room(1) - 0.5) continue;
      if (overlaps(floor_placed, c, r, 0.1)) continue;
      d.c = c;
      ok = true;
    }
    if (!ok) continue;
    floor_placed.push_back({d.c, r});
    desks.push_back(d);
  }
  for (const auto& d : desks) objs->push_back(d);

  // Desk objects: on the desks' top faces, footprints disjoint.
  const auto& dc = spec.desk_classes.empty() ? kDeskClasses : spec.desk_classes;
  std::vector<std::vector<Placed>> on_desk(desks.size());
  // Classes are taken in a shuffled round-robin (variety), a random one
  // when the first choice does not fit.
  const std::vector<std::size_t> dorder = shuffled(dc.size(), rng);
  for (int k = 0; k < spec.desk_objects && !desks.empty(); ++k) {
    bool placed = false;
    for (int tries = 0; tries < 6 && !placed; ++tries) {  // another class if this one does not fit
      const std::size_t pick = tries == 0 ? dorder[static_cast<std::size_t>(k) % dorder.size()]
                                          : static_cast<std::size_t>(rng.below(static_cast<int>(dc.size())));
      const ClassInfo* ci = find_class(dc[pick]);
      const std::size_t di = static_cast<std::size_t>(rng.below(static_cast<int>(desks.size())));
      const Object& d = desks[di];
      Object o = sample_object(*ci, spec, rng, false);
      const double r = footprint_radius(o);
      const double top = d.c(2) + vertical_half(d.shape, d.R, d.half);
      // sample in the desk's frame, inside its top rectangle (for an
      // ellipsoid desk: inside the inscribed rectangle).
      const double f = d.shape == Shape::kBox ? 1.0 : 0.7;
      const double ax = f * d.half(0) - r, ay = f * d.half(1) - r;
      if (ax <= 0 || ay <= 0) continue;
      for (int attempt = 0; attempt < 60 && !placed; ++attempt) {
        const Vec3 local = draw3(rng, -ax, ax, -ay, ay, 0, 0);
        Vec3 c = d.c + dm::mul(d.R, local);
        c(2) = top + vertical_half(o.shape, o.R, o.half);
        if (overlaps(on_desk[di], c, r, 0.02)) continue;
        o.c = c;
        on_desk[di].push_back({c, r});
        objs->push_back(o);
        placed = true;
      }
    }
  }

  // Floor objects: anywhere in the room away from the walls and each other.
  const auto& fc = spec.floor_classes.empty() ? kFloorClasses : spec.floor_classes;
  const std::vector<std::size_t> forder = shuffled(fc.size(), rng);
  for (int k = 0; k < spec.floor_objects; ++k) {
    const ClassInfo* ci = find_class(fc[forder[static_cast<std::size_t>(k) % forder.size()]]);
    Object o = sample_object(*ci, spec, rng, !ci->on_desk && ci->orientation != 2);
    const double r = footprint_radius(o);
    for (int attempt = 0; attempt < 200; ++attempt) {
      // chairs near the desks, the rest anywhere.
      Vec3 c;
      if (ci->label == "chair" && !desks.empty() && attempt < 100) {
        const Object& d = desks[static_cast<std::size_t>(rng.below(static_cast<int>(desks.size())))];
        const double a = rng.uniform(-kPi, kPi);
        c = d.c + Vec3(det_cos(a), det_sin(a), 0) * (std::sqrt(d.half(0) * d.half(0) + d.half(1) * d.half(1)) * 0.8 + r);
      } else {
        c = draw3(rng, 0.3, room(0) - 0.3, 0.3, room(1) - 0.3, 0, 0);
      }
      c(2) = vertical_half(o.shape, o.R, o.half);
      if (c(0) - r < 0.05 || c(0) + r > room(0) - 0.05 || c(1) - r < 0.05 || c(1) + r > room(1) - 0.05) continue;
      if (overlaps(floor_placed, c, r, 0.05)) continue;
      o.c = c;
      floor_placed.push_back({c, r});
      objs->push_back(o);
      break;
    }
  }
}

// ---------------------------------------------------------------------------
// Trajectories
// ---------------------------------------------------------------------------
Vec3 catmull_rom(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& p3, double t) {
  const double t2 = t * t, t3 = t2 * t;
  return 0.5 * ((2.0 * p1) + (-p0 + p2) * t + (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) * t2 +
                (-p0 + 3.0 * p1 - 3.0 * p2 + p3) * t3);
}

bool camera_free(const Vec3& p, const std::vector<Object>& objs, const Vec3& room) {
  if (p(0) < 0.35 || p(1) < 0.35 || p(0) > room(0) - 0.35 || p(1) > room(1) - 0.35) return false;
  if (p(2) < 0.3 || p(2) > room(2) - 0.3) return false;
  for (const auto& o : objs)
    if (dm::norm(Vec3(p - o.c)) < bounding_radius(o) + 0.35) return false;
  return true;
}

/// Centre of interest: the mean of the desk tops (or of all objects).
Vec3 interest_centre(const std::vector<Object>& objs, const Vec3& room) {
  Vec3 c = Vec3::Zero();
  int n = 0;
  for (const auto& o : objs) {
    c += o.c;
    ++n;
  }
  if (n == 0) return Vec3(room(0) / 2, room(1) / 2, 0.7);
  return c / n;
}

struct Shake {
  double amp[6], freq[6], phase[6];
};
Shake make_shake(Rng& rng) {
  Shake s;
  for (int k = 0; k < 6; ++k) {
    s.amp[k] = rng.uniform(0.5, 1.0);
    s.freq[k] = rng.uniform(0.7, 3.5);
    s.phase[k] = rng.uniform(0.0, 2 * kPi);
  }
  return s;
}
double shake_at(const Shake& s, int k, double t) {
  return s.amp[k] * det_sin(2 * kPi * s.freq[k] * t + s.phase[k]);
}

/// Smooth look-at targets: object centres, one per dwell period, blended.
Vec3 look_target(const std::vector<Vec3>& targets, double t, double dwell) {
  const double x = t / dwell;
  const std::size_t i = static_cast<std::size_t>(std::floor(x));
  const double f = x - std::floor(x);
  const Vec3& a = targets[std::min(i, targets.size() - 1)];
  const Vec3& b = targets[std::min(i + 1, targets.size() - 1)];
  // hold for the first half of the period, then move smoothly to the next.
  const double g = f < 0.5 ? 0.0 : (f - 0.5) * 2.0;
  const double s = g * g * (3.0 - 2.0 * g);
  return a + (b - a) * s;
}

void walk_trajectory(const SceneSpec& spec, const std::vector<Object>& objs, const Vec3& room, Rng& rng,
                     std::vector<Pose>* poses) {
  const int n = spec.frames;
  const double duration = n / spec.fps;
  const Vec3 centre = interest_centre(objs, room);
  // Waypoints on a wobbly ring around the centre of interest, so the camera
  // sees the objects from many sides.
  std::vector<Vec3> wp;
  double ang = rng.uniform(-kPi, kPi);
  const double need = spec.speed * duration + 2.0;
  double len = 0;
  const double rmax = 0.5 * std::min(room(0), room(1)) - 0.4;
  for (int guard = 0; guard < 5000 && (wp.size() < 4 || len < need); ++guard) {
    Vec3 p;
    bool ok = false;
    for (int attempt = 0; attempt < 50 && !ok; ++attempt) {
      const double a = ang + rng.uniform(0.3, 0.9);
      const double r = std::min(rmax, rng.uniform(1.2, 2.4));
      p = Vec3(centre(0) + r * det_cos(a), centre(1) + r * det_sin(a), rng.uniform(1.15, 1.6));
      if (camera_free(p, objs, room)) {
        ok = true;
        ang = a;
      }
    }
    if (!ok) {  // fall back: a free point anywhere
      for (int attempt = 0; attempt < 200 && !ok; ++attempt) {
        p = draw3(rng, 0.4, room(0) - 0.4, 0.4, room(1) - 0.4, 1.15, 1.6);
        ok = camera_free(p, objs, room);
      }
      if (!ok) p = Vec3(0.4, 0.4, std::min(1.4, room(2) - 0.35));
    }
    if (!wp.empty()) len += dm::norm(Vec3(p - wp.back()));
    wp.push_back(p);
  }
  // Dense spline samples and their arc length.
  std::vector<Vec3> dense;
  std::vector<double> arc;
  const int sub = 50;
  for (std::size_t k = 1; k + 2 < wp.size(); ++k)
    for (int j = 0; j < sub; ++j) dense.push_back(catmull_rom(wp[k - 1], wp[k], wp[k + 1], wp[k + 2], j / double(sub)));
  dense.push_back(wp[wp.size() - 2]);
  arc.push_back(0);
  for (std::size_t k = 1; k < dense.size(); ++k) arc.push_back(arc.back() + dm::norm(Vec3(dense[k] - dense[k - 1])));
  // Look-at targets.
  std::vector<Vec3> targets;
  const int nt = static_cast<int>(duration / spec.look_dwell) + 3;
  for (int k = 0; k < nt; ++k) {
    if (objs.empty()) {
      targets.push_back(centre);
      continue;
    }
    const Object& o = objs[static_cast<std::size_t>(rng.below(static_cast<int>(objs.size())))];
    targets.push_back(0.5 * (o.c + centre) + Vec3(0, 0, 0.1));
  }
  const Shake sh = make_shake(rng);
  std::size_t seg = 0;
  for (int i = 0; i < n; ++i) {
    const double t = i / spec.fps;
    const double s = std::min(spec.speed * t, arc.back());
    while (seg + 2 < arc.size() && arc[seg + 1] < s) ++seg;
    const double span = arc[seg + 1] - arc[seg];
    const double f = span > 0 ? (s - arc[seg]) / span : 0.0;
    Vec3 p = dense[seg] + (dense[seg + 1] - dense[seg]) * f;
    p += spec.shake * Vec3(shake_at(sh, 0, t), shake_at(sh, 1, t), shake_at(sh, 2, t));
    Pose T;
    T.t = p;
    T.R = dm::mul(look_at(p, look_target(targets, t, spec.look_dwell)),
                  det_exp(2.0 * spec.shake * Vec3(shake_at(sh, 3, t), shake_at(sh, 4, t), shake_at(sh, 5, t))));
    poses->push_back(T);
  }
}

void orbit_trajectory(const SceneSpec& spec, const std::vector<Object>& objs, const Vec3& room, Rng& rng,
                      std::vector<Pose>* poses) {
  const int n = spec.frames;
  Vec3 centre = interest_centre(objs, room);
  const double r = std::min(spec.orbit_radius, 0.5 * std::min(room(0), room(1)) - 0.4);
  const double a0 = rng.uniform(-kPi, kPi);
  // angular rate from the tangential speed, capped by the requested sweep.
  const double duration = n / spec.fps;
  const double rate = std::min(spec.speed / std::max(r, 0.1), spec.orbit_sweep / std::max(duration, 1e-9));
  const Shake sh = make_shake(rng);
  for (int i = 0; i < n; ++i) {
    const double t = i / spec.fps;
    const double a = a0 + rate * t;
    const double rr = r * (1.0 + 0.08 * det_sin(0.9 * a + sh.phase[0]));
    Vec3 p(centre(0) + rr * det_cos(a), centre(1) + rr * det_sin(a),
           spec.orbit_height + 0.1 * det_sin(1.3 * a + sh.phase[1]));
    p += spec.shake * Vec3(shake_at(sh, 0, t), shake_at(sh, 1, t), shake_at(sh, 2, t));
    p(0) = std::min(std::max(p(0), 0.3), room(0) - 0.3);
    p(1) = std::min(std::max(p(1), 0.3), room(1) - 0.3);
    const Vec3 target = centre + Vec3(0.25 * det_sin(0.7 * a + sh.phase[2]), 0.25 * det_cos(0.5 * a + sh.phase[3]), 0.05);
    Pose T;
    T.t = p;
    T.R = dm::mul(look_at(p, target),
                  det_exp(2.0 * spec.shake * Vec3(shake_at(sh, 3, t), shake_at(sh, 4, t), shake_at(sh, 5, t))));
    poses->push_back(T);
  }
}

struct TumPose {
  double t;
  Vec3 p;
  Vec4 q;  // w x y z
};

/// The trajectory through io's TUM reader (bad lines are warnings "file:line"
/// and skipped), the quaternion as written, normalised (w x y z).
bool read_tum(const std::string& path, std::vector<TumPose>* out, Diagnostics& diag) {
  std::vector<TumFields> rows;
  if (!read_tum_fields(path, rows, diag)) return false;
  for (const auto& r : rows)
    out->push_back({r.t_s, Vec3(r.v[0], r.v[1], r.v[2]), Vec4(r.v[6], r.v[3], r.v[4], r.v[5]).normalized()});
  if (out->size() < 2) {
    diag.error(path, 0, "trajectory has fewer than 2 poses");
    return false;
  }
  return true;
}

/// Sample the TUM trajectory at spec.fps from its first stamp (linear
/// translation, normalised-lerp rotation). Fills stamps and raw poses.
void sample_tum(const std::vector<TumPose>& tp, const SceneSpec& spec, std::vector<double>* stamps,
                std::vector<Pose>* poses) {
  std::size_t k = 0;
  for (int i = 0; i < spec.frames; ++i) {
    const double t = tp.front().t + i / spec.fps;
    if (t > tp.back().t) break;
    while (k + 2 < tp.size() && tp[k + 1].t < t) ++k;
    const TumPose& a = tp[k];
    const TumPose& b = tp[k + 1];
    const double f = std::min(1.0, std::max(0.0, (t - a.t) / (b.t - a.t)));
    Vec4 qb = b.q;
    if (a.q.dot(qb) < 0) qb = -qb;
    const Vec4 q = a.q + (qb - a.q) * f;
    Pose T;
    T.t = a.p + (b.p - a.p) * f;
    T.R = quat_to_R(q(0), q(1), q(2), q(3));
    poses->push_back(T);
    stamps->push_back(t);
  }
}

// ---------------------------------------------------------------------------
// Odometry and IMU
// ---------------------------------------------------------------------------
void make_odometry(const Scene& sc, Rng& rng, std::vector<Pose>* odo) {
  const SceneSpec& s = sc.spec;
  odo->clear();
  if (sc.gt.empty()) return;
  odo->push_back(sc.gt[0]);
  for (std::size_t i = 1; i < sc.gt.size(); ++i) {
    const Pose rel = dm::compose(dm::inverse(sc.gt[i - 1]), sc.gt[i]);
    const double dt = dm::norm(rel.t);
    // rotation angle from the quaternion (2 |q_xyz| ~ angle; sqrt only, no libm)
    const Vec4 q = quat_wxyz(rel.R);
    const double da = 2.0 * dm::norm(Vec3(q(1), q(2), q(3)));
    const double st = s.odo_trans_noise * dt + s.odo_floor_trans;
    const double sr = s.odo_rot_noise * da + s.odo_floor_rot;
    Vec6 d;
    for (int k = 0; k < 3; ++k) d(k) = rng.normal(0.0, st);
    for (int k = 3; k < 6; ++k) d(k) = rng.normal(0.0, sr);
    // constant yaw drift about gravity, expressed in the previous camera frame
    const Vec3 up_c = dm::tmul(sc.gt[i - 1].R, Vec3(0, 0, 1));
    Pose noisy = rel;
    noisy.t = rel.t + d.head<3>();
    noisy.R = dm::mul(dm::mul(det_exp(s.odo_yaw_bias * dt * up_c), rel.R), det_exp(Vec3(d.tail<3>())));
    Pose next = dm::compose(odo->back(), noisy);
    next.R = dm::orthonormalize(next.R);
    odo->push_back(next);
  }
}

}  // namespace

bool build_scene(const SceneSpec& spec, std::uint64_t seed, Scene* out, Diagnostics& diag) {
  Scene sc;
  sc.spec = spec;
  sc.seed = seed;
  if (spec.frames < 1 || spec.width < 8 || spec.height < 8 || !(spec.fps > 0)) {
    diag.error("scene", 0, "frames, width, height and fps must be positive");
    return false;
  }
  Intrinsics& K = sc.K;
  if (spec.intrinsics_set) {
    K.fx = spec.fx, K.fy = spec.fy, K.cx = spec.cx, K.cy = spec.cy;
  } else {
    // 525 px focal length at 640 px wide (Kinect-like), scaled.
    const double f = 525.0 * spec.width / 640.0;
    K.fx = f, K.fy = f, K.cx = 0.5 * spec.width - 0.5, K.cy = 0.5 * spec.height - 0.5;
  }
  K.width = spec.width, K.height = spec.height;

  Rng lay(stream_seed(seed, kLayout)), traj(stream_seed(seed, kTrajectory));
  Vec3 room = spec.room;
  std::vector<Pose> tum_poses;
  std::vector<double> tum_stamps;
  if (spec.trajectory == TrajectoryKind::kTum) {
    std::vector<TumPose> tp;
    if (!read_tum(spec.tum_path, &tp, diag)) return false;
    sample_tum(tp, spec, &tum_stamps, &tum_poses);
    // Centre the room on what the camera looks at (1.5 m ahead, mean).
    Vec3 look = Vec3::Zero();
    Vec3 lo = tum_poses[0].t, hi = tum_poses[0].t;
    for (const auto& T : tum_poses) {
      look += T.t + 1.5 * T.R.col(2);
      lo = lo.cwiseMin(T.t);
      hi = hi.cwiseMax(T.t);
    }
    look /= static_cast<double>(tum_poses.size());
    const double ex = 2.0 * std::max(std::fabs(hi(0) - look(0)), std::fabs(lo(0) - look(0))) + 1.4;
    const double ey = 2.0 * std::max(std::fabs(hi(1) - look(1)), std::fabs(lo(1) - look(1))) + 1.4;
    room(0) = std::max(room(0), ex);
    room(1) = std::max(room(1), ey);
    const double dz = lo(2) < 0.4 ? 0.4 - lo(2) : 0.0;
    room(2) = std::max(room(2), hi(2) + dz + 0.5);
    const Vec3 shift(room(0) / 2 - look(0), room(1) / 2 - look(1), dz);
    for (auto& T : tum_poses) T.t += shift;
  }
  sc.spec.room = room;

  for (const auto& o : spec.fixed_objects) sc.objects.push_back(o);
  if (spec.random_objects) layout(spec, room, lay, &sc.objects);

  if (spec.trajectory == TrajectoryKind::kTum) {
    sc.gt = tum_poses;
    sc.stamps = tum_stamps;
  } else {
    if (spec.trajectory == TrajectoryKind::kOrbit) orbit_trajectory(spec, sc.objects, room, traj, &sc.gt);
    else walk_trajectory(spec, sc.objects, room, traj, &sc.gt);
    for (int i = 0; i < spec.frames; ++i) sc.stamps.push_back(spec.t0 + i / spec.fps);
  }
  // Drop random objects the camera would pass through (an orbit or a spline
  // between free waypoints may still graze one); fixed objects stay, with a
  // warning.
  {
    std::vector<Object> kept;
    for (std::size_t k = 0; k < sc.objects.size(); ++k) {
      Object& o = sc.objects[k];
      if (o.dropped) continue;  // a scene.txt's record of a dropped object
      bool hit = false;
      for (const auto& T : sc.gt)
        if (dm::norm(Vec3(T.t - o.c)) < bounding_radius(o) + 0.25) {
          hit = true;
          break;
        }
      if (hit && k < spec.fixed_objects.size())
        diag.warning("scene", 0, "the camera passes within 0.25 m of fixed object " + std::to_string(k + 1) + " (" + o.label + ")");
      if (!hit || k < spec.fixed_objects.size()) kept.push_back(o);
      else o.dropped = true;
    }
    sc.planned = sc.objects;
    sc.objects = kept;
  }
  for (std::size_t k = 0; k < sc.objects.size(); ++k) sc.objects[k].instance = static_cast<int>(k) + 1;

  Rng odo_rng(stream_seed(seed, kOdometry)), acc_rng(stream_seed(seed, kAccel));
  make_odometry(sc, odo_rng, &sc.odometry);
  for (const auto& T : sc.gt) {
    Vec3 a = dm::tmul(T.R, Vec3(0, 0, 9.81));
    for (int k = 0; k < 3; ++k) a(k) += acc_rng.normal(0.0, spec.accel_noise);
    sc.accel.push_back(a);
  }
  *out = sc;
  return true;
}

}  // namespace objslam::sim::synth
