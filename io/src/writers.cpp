// Output files of a run (see writers.hpp).
#include "objslam/io/writers.hpp"

#include <cmath>
#include <cstdio>

#include "objslam/io/atomic_file.hpp"
#include "objslam/io/csv.hpp"
#include "objslam/io/tum.hpp"

namespace objslam::io {
namespace {
Eigen::Quaterniond canonical(const Eigen::Quaterniond& q0) {
  Eigen::Quaterniond q = q0;
  const double n = q.norm();
  if (!(n > 0) || !std::isfinite(n)) return Eigen::Quaterniond::Identity();
  q.coeffs() /= n;
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  return q;
}
constexpr double kPi = 3.14159265358979323846;
}  // namespace

std::string map_csv_text(const std::vector<MapRow>& rows) {
  bool inst = false, shape = false, uncon = false;
  for (const auto& r : rows) inst = inst || r.instance >= 0, shape = shape || r.box, uncon = uncon || r.constrained == 0;
  // Optional columns, written when some row needs them: a map of constrained
  // ellipsoids only reads as before.
  std::string s = "id,label,cx,cy,cz,ax,ay,az,qw,qx,qy,qz,observations";
  if (shape) s += ",shape";
  if (uncon) s += ",constrained";
  s += inst ? ",instance\n" : "\n";
  char buf[512];
  for (const auto& r : rows) {
    const Eigen::Quaterniond q = canonical(r.q);
    std::snprintf(buf, sizeof buf, "%u,%s,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%d", r.id,
                  csv_quote(r.label).c_str(), r.c.x(), r.c.y(), r.c.z(), r.a.x(), r.a.y(), r.a.z(), q.w(), q.x(), q.y(),
                  q.z(), r.observations);
    s += buf;
    if (shape) s += r.box ? ",box" : ",ellipsoid";
    if (uncon) s += r.constrained == 0 ? ",0" : ",1";
    if (inst) s += "," + std::to_string(r.instance);
    s += '\n';
  }
  return s;
}

std::string trajectory_text(const std::vector<TrajectoryRow>& rows) {
  std::string s = "# timestamp tx ty tz qx qy qz qw\n";
  char buf[256];
  for (const auto& r : rows) {
    double f[7];
    pose_to_tum(r.T_w_c, f);
    std::snprintf(buf, sizeof buf, " %.6f %.6f %.6f %.6f %.6f %.6f %.6f\n", f[0], f[1], f[2], f[3], f[4], f[5], f[6]);
    s += format_timestamp(r.t_ns);
    s += buf;
  }
  return s;
}

std::string timing_csv_text(const std::vector<std::string>& stages, const std::vector<TimingRow>& rows) {
  std::string s = "timestamp";
  for (const auto& st : stages) s += "," + csv_quote(st);
  s += ",total\n";
  char buf[64];
  for (const auto& r : rows) {
    s += format_timestamp(r.t_ns);
    double total = 0;
    for (std::size_t k = 0; k < stages.size(); ++k) {
      const double v = k < r.ms.size() ? r.ms[k] : 0.0;
      total += v;
      std::snprintf(buf, sizeof buf, ",%.3f", v);
      s += buf;
    }
    std::snprintf(buf, sizeof buf, ",%.3f\n", total);
    s += buf;
  }
  return s;
}

std::array<std::uint8_t, 3> label_colour(const std::string& label) {
  std::uint32_t h = 2166136261u;
  for (unsigned char c : label) {
    h ^= c;
    h *= 16777619u;
  }
  // hue in 360 integer steps, saturation 0.75, value 0.95: integer HSV -> RGB
  const int hue = static_cast<int>(h % 360u);
  const int v = 242;                // 0.95 * 255
  const int m = v - (v * 3) / 4;    // v * (1 - s)
  const int sector = hue / 60, f = hue % 60;
  const int up = m + (v - m) * f / 60, down = v - (v - m) * f / 60;
  int r = 0, g = 0, b = 0;
  switch (sector) {
    case 0: r = v, g = up, b = m; break;
    case 1: r = down, g = v, b = m; break;
    case 2: r = m, g = v, b = up; break;
    case 3: r = m, g = down, b = v; break;
    case 4: r = up, g = m, b = v; break;
    default: r = v, g = m, b = down; break;
  }
  return {static_cast<std::uint8_t>(r), static_cast<std::uint8_t>(g), static_cast<std::uint8_t>(b)};
}

std::string map_ply_text(const std::vector<MapRow>& rows, int rings, int segments) {
  if (rings < 3) rings = 3;
  if (segments < 3) segments = 3;
  const std::size_t nv = 2 + static_cast<std::size_t>(rings - 1) * static_cast<std::size_t>(segments);
  const std::size_t nf = 2 * static_cast<std::size_t>(segments) * static_cast<std::size_t>(rings - 1);
  std::string s = "ply\nformat ascii 1.0\ncomment objslam map: one ellipsoid per landmark\n";
  s += "element vertex " + std::to_string(nv * rows.size()) + "\n";
  s += "property float x\nproperty float y\nproperty float z\n";
  s += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  s += "element face " + std::to_string(nf * rows.size()) + "\n";
  s += "property list uchar int vertex_indices\nend_header\n";
  char buf[160];
  for (const auto& r : rows) {
    const auto col = label_colour(r.label);
    const Mat3 R = canonical(r.q).toRotationMatrix();
    auto emit = [&](const Vec3& u0) {
      // A box-shaped landmark: the same mesh, its vertices pushed out to the
      // box's surface along their direction (central projection on the cube).
      const Vec3 u = r.box ? Vec3(u0 / u0.cwiseAbs().maxCoeff()) : u0;
      const Vec3 p = r.c + R * r.a.cwiseProduct(u);
      std::snprintf(buf, sizeof buf, "%.6f %.6f %.6f %u %u %u\n", p.x(), p.y(), p.z(), col[0], col[1], col[2]);
      s += buf;
    };
    emit(Vec3(0, 0, 1));
    for (int i = 1; i < rings; ++i) {
      const double th = kPi * i / rings;
      for (int j = 0; j < segments; ++j) {
        const double ph = 2 * kPi * j / segments;
        emit(Vec3(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th)));
      }
    }
    emit(Vec3(0, 0, -1));
  }
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const std::size_t base = k * nv;
    auto ring_v = [&](int i, int j) { return base + 1 + static_cast<std::size_t>(i - 1) * static_cast<std::size_t>(segments) + static_cast<std::size_t>(j % segments); };
    auto tri = [&](std::size_t a, std::size_t b, std::size_t c) {
      std::snprintf(buf, sizeof buf, "3 %zu %zu %zu\n", a, b, c);
      s += buf;
    };
    for (int j = 0; j < segments; ++j) tri(base, ring_v(1, j), ring_v(1, j + 1));
    for (int i = 1; i < rings - 1; ++i) {
      for (int j = 0; j < segments; ++j) {
        tri(ring_v(i, j), ring_v(i + 1, j), ring_v(i + 1, j + 1));
        tri(ring_v(i, j), ring_v(i + 1, j + 1), ring_v(i, j + 1));
      }
    }
    const std::size_t bottom = base + nv - 1;
    for (int j = 0; j < segments; ++j) tri(ring_v(rings - 1, j), bottom, ring_v(rings - 1, j + 1));
  }
  return s;
}

bool write_map_csv(const std::string& path, const std::vector<MapRow>& rows, Diagnostics& diag) {
  return write_file_atomic(path, map_csv_text(rows), diag);
}
bool thin_if_full(std::vector<TrajectoryRow>* rows, std::size_t max_rows) {
  if (rows->size() < max_rows) return false;
  std::size_t k = 0;
  for (std::size_t i = 0; i < rows->size(); i += 2) (*rows)[k++] = (*rows)[i];
  rows->resize(k);
  return true;
}

bool write_trajectory(const std::string& path, const std::vector<TrajectoryRow>& rows, Diagnostics& diag) {
  return write_file_atomic(path, trajectory_text(rows), diag);
}
bool write_timing_csv(const std::string& path, const std::vector<std::string>& stages,
                      const std::vector<TimingRow>& rows, Diagnostics& diag) {
  return write_file_atomic(path, timing_csv_text(stages, rows), diag);
}
bool write_map_ply(const std::string& path, const std::vector<MapRow>& rows, Diagnostics& diag) {
  return write_file_atomic(path, map_ply_text(rows), diag);
}

std::string json_escape(const std::string& s) {
  std::string o = "\"";
  char buf[8];
  for (unsigned char c : s) {
    switch (c) {
      case '"': o += "\\\""; break;
      case '\\': o += "\\\\"; break;
      case '\n': o += "\\n"; break;
      case '\r': o += "\\r"; break;
      case '\t': o += "\\t"; break;
      default:
        if (c < 0x20) {
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          o += buf;
        } else {
          o.push_back(static_cast<char>(c));
        }
    }
  }
  return o + "\"";
}

namespace {
std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}
}  // namespace

JsonObject& JsonObject::add(const std::string& key, double v) {
  items_.emplace_back(key, json_number(v));
  kind_.push_back(0);
  return *this;
}
JsonObject& JsonObject::add(const std::string& key, std::int64_t v) {
  items_.emplace_back(key, std::to_string(v));
  kind_.push_back(0);
  return *this;
}
JsonObject& JsonObject::add(const std::string& key, bool v) {
  items_.emplace_back(key, v ? "true" : "false");
  kind_.push_back(0);
  return *this;
}
JsonObject& JsonObject::add(const std::string& key, const std::string& v) {
  items_.emplace_back(key, json_escape(v));
  kind_.push_back(0);
  return *this;
}
JsonObject& JsonObject::add(const std::string& key, const JsonObject& v) {
  items_.emplace_back(key, std::string());
  nested_.emplace_back(key, v);
  kind_.push_back(static_cast<int>(nested_.size()));
  return *this;
}
JsonObject& JsonObject::add(const std::string& key, const std::vector<double>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + json_number(v[i]);
  items_.emplace_back(key, s + "]");
  kind_.push_back(0);
  return *this;
}
JsonObject& JsonObject::add(const std::string& key, const std::vector<std::string>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + json_escape(v[i]);
  items_.emplace_back(key, s + "]");
  kind_.push_back(0);
  return *this;
}

std::string JsonObject::str(int indent) const {
  if (items_.empty()) return indent == 0 ? "{}\n" : "{}";
  const std::string pad(static_cast<std::size_t>(indent + 2), ' ');
  std::string s = "{\n";
  for (std::size_t i = 0; i < items_.size(); ++i) {
    s += pad + json_escape(items_[i].first) + ": ";
    s += kind_[i] == 0 ? items_[i].second : nested_[static_cast<std::size_t>(kind_[i] - 1)].second.str(indent + 2);
    s += i + 1 < items_.size() ? ",\n" : "\n";
  }
  s += std::string(static_cast<std::size_t>(indent), ' ') + "}";
  if (indent == 0) s += "\n";
  return s;
}

bool write_summary_json(const std::string& path, const JsonObject& summary, Diagnostics& diag) {
  return write_file_atomic(path, summary.str(), diag);
}

}  // namespace objslam::io
