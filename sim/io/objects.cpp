// objects.csv (see objects.hpp).
#include "objslam/sim/objects.hpp"

#include <cmath>
#include <cstdio>

#include "objslam/io/atomic_file.hpp"
#include "objslam/io/csv.hpp"
#include "objslam/sim/io_names.hpp"

namespace objslam::sim {

bool parse_objects_csv(const std::string& text, const std::string& file, std::vector<ObjectRow>& out,
                       Diagnostics& diag) {
  CsvTable t;
  if (!t.parse(text, file, {"instance", "label", "cx", "cy", "cz", "dx", "dy", "dz", "qw", "qx", "qy", "qz"}, {}, diag))
    return false;
  const int c_label = t.column("label");
  for (const auto& r : t.rows()) {
    ObjectRow o;
    o.line = r.line;
    double qw, qx, qy, qz;
    if (!csv_int(t, r, "instance", file, diag, o.instance) || !csv_double(t, r, "cx", file, diag, o.c.x()) ||
        !csv_double(t, r, "cy", file, diag, o.c.y()) || !csv_double(t, r, "cz", file, diag, o.c.z()) ||
        !csv_double(t, r, "dx", file, diag, o.d.x()) || !csv_double(t, r, "dy", file, diag, o.d.y()) ||
        !csv_double(t, r, "dz", file, diag, o.d.z()) || !csv_double(t, r, "qw", file, diag, qw) ||
        !csv_double(t, r, "qx", file, diag, qx) || !csv_double(t, r, "qy", file, diag, qy) ||
        !csv_double(t, r, "qz", file, diag, qz))
      continue;
    o.label = r.fields[static_cast<std::size_t>(c_label)];
    if (o.label.empty()) {
      diag.warning(file, r.line, "empty label; line skipped");
      continue;
    }
    if (!(o.d.minCoeff() > 0)) {
      diag.warning(file, r.line, "extents dx, dy, dz must be positive; line skipped");
      continue;
    }
    o.q = Eigen::Quaterniond(qw, qx, qy, qz);
    const double n = o.q.norm();
    if (!(n > 1e-6)) {
      diag.warning(file, r.line, "zero quaternion; line skipped");
      continue;
    }
    o.q.coeffs() /= n;
    bool dup = false;
    for (const auto& p : out) {
      if (p.instance == o.instance) {
        diag.warning(file, r.line,
                     "instance " + std::to_string(o.instance) + " repeated (first at line " + std::to_string(p.line) +
                         "); line skipped");
        dup = true;
        break;
      }
    }
    if (!dup) out.push_back(o);
  }
  return true;
}

bool read_objects_csv(const std::string& path, std::vector<ObjectRow>& out, Diagnostics& diag) {
  std::string text;
  if (!read_text_file(path, text, diag)) return false;
  return parse_objects_csv(text, path, out, diag);
}

std::string objects_csv_text(const std::vector<ObjectRow>& rows) {
  std::string s = "instance,label,cx,cy,cz,dx,dy,dz,qw,qx,qy,qz\n";
  char buf[512];
  for (const auto& o : rows) {
    Eigen::Quaterniond q = o.q.normalized();
    if (q.w() < 0) q.coeffs() = -q.coeffs();
    std::snprintf(buf, sizeof buf, "%d,%s,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f\n", o.instance,
                  csv_quote(o.label).c_str(), o.c.x(), o.c.y(), o.c.z(), o.d.x(), o.d.y(), o.d.z(), q.w(), q.x(),
                  q.y(), q.z());
    s += buf;
  }
  return s;
}

bool write_objects_csv(const std::string& path, const std::vector<ObjectRow>& rows, Diagnostics& diag) {
  return write_file_atomic(path, objects_csv_text(rows), diag);
}

}  // namespace objslam::sim
