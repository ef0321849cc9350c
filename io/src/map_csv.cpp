// map.csv and map_history.csv readers (see map_csv.hpp). Every problem is
// reported as file:line.
#include "objslam/io/map_csv.hpp"

#include <Eigen/Geometry>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>

#include "objslam/io/csv.hpp"

namespace objslam::io {
namespace {

bool parse_long(const std::string& s, long* v) {
  if (s.empty()) return false;
  errno = 0;
  char* end = nullptr;
  const long x = std::strtol(s.c_str(), &end, 10);
  if (end != s.c_str() + s.size() || errno == ERANGE) return false;
  *v = x;
  return true;
}

/// A CSV table with a header; rows are looked up by column name.
class CsvReader {
 public:
  CsvReader(const std::string& path, Diagnostics& diag) : path_(path), diag_(diag), in_(path) {}

  /// Opens and reads the header; checks the required columns are present.
  bool open(const std::vector<std::string>& required) {
    if (!in_) {
      diag_.error(path_, 0, "cannot open file");
      return false;
    }
    std::string line;
    while (std::getline(in_, line)) {
      ++line_no_;
      if (is_blank_or_comment(line)) continue;
      const std::vector<std::string> names = split_csv(line);
      for (std::size_t i = 0; i < names.size(); ++i) col_[names[i]] = i;
      for (const auto& r : required) {
        if (!col_.count(r)) {
          diag_.error(path_, line_no_, "header lacks column '" + r + "'");
          return false;
        }
      }
      ncols_ = names.size();
      return true;
    }
    diag_.error(path_, 0, "empty file (no header)");
    return false;
  }

  bool has(const std::string& name) const { return col_.count(name) != 0; }

  /// Next data row; false at the end of the file. Rows with the wrong number
  /// of fields are reported and skipped here.
  bool next() {
    std::string line;
    while (std::getline(in_, line)) {
      ++line_no_;
      if (is_blank_or_comment(line)) continue;
      bool quotes_ok = true;
      fields_ = split_csv(line, &quotes_ok);
      if (!quotes_ok) {
        err("unterminated quote");
        continue;
      }
      if (fields_.size() != ncols_) {
        err("expected " + std::to_string(ncols_) + " fields, found " + std::to_string(fields_.size()));
        continue;
      }
      return true;
    }
    return false;
  }

  bool num(const std::string& name, double* v) {
    const std::string& f = fields_[col_.at(name)];
    if (parse_double(f, *v)) return true;
    err("column '" + name + "': not a finite number: '" + f + "'");
    return false;
  }
  bool integer(const std::string& name, long* v) {
    const std::string& f = fields_[col_.at(name)];
    if (parse_long(f, v)) return true;
    err("column '" + name + "': not an integer: '" + f + "'");
    return false;
  }
  std::string str(const std::string& name) const { return fields_[col_.at(name)]; }
  void err(const std::string& msg) { diag_.error(path_, line_no_, msg); }
  void warn(const std::string& msg) { diag_.warning(path_, line_no_, msg); }

 private:
  std::string path_;
  Diagnostics& diag_;
  std::ifstream in_;
  long line_no_ = 0;
  std::map<std::string, std::size_t> col_;
  std::size_t ncols_ = 0;
  std::vector<std::string> fields_;
};

/// Quaternion (w, x, y, z) -> rotation; false for a (near) zero quaternion.
bool quat_to_R(double w, double x, double y, double z, Mat3* R) {
  const double n = std::sqrt(w * w + x * x + y * y + z * z);
  if (!(n > 1e-9)) return false;
  *R = Eigen::Quaterniond(w / n, x / n, y / n, z / n).toRotationMatrix();
  return true;
}

bool read_rotation(CsvReader& rd, Mat3* R) {
  double w, x, y, z;
  if (!rd.num("qw", &w) || !rd.num("qx", &x) || !rd.num("qy", &y) || !rd.num("qz", &z)) return false;
  if (!quat_to_R(w, x, y, z, R)) {
    rd.err("zero quaternion");
    return false;
  }
  return true;
}

bool read_vec(CsvReader& rd, const char* a, const char* b, const char* c, Vec3* v) {
  double x, y, z;
  if (!rd.num(a, &x) || !rd.num(b, &y) || !rd.num(c, &z)) return false;
  *v = Vec3(x, y, z);
  return true;
}

bool read_est_rows(const std::string& path, bool history, std::vector<EstObject>& out, Diagnostics& diag) {
  CsvReader rd(path, diag);
  std::vector<std::string> req = {"id", "label", "cx", "cy", "cz", "ax", "ay", "az",
                                  "qw", "qx", "qy", "qz", "observations"};
  if (history) req.insert(req.begin(), "t");
  if (!rd.open(req)) return false;
  const bool has_instance = rd.has("instance");
  const bool has_shape = rd.has("shape");
  const bool has_constrained = rd.has("constrained");
  while (rd.next()) {
    EstObject e;
    if (history && !rd.num("t", &e.t)) continue;
    if (!rd.integer("id", &e.id)) continue;
    e.label = rd.str("label");
    if (!read_vec(rd, "cx", "cy", "cz", &e.c) || !read_vec(rd, "ax", "ay", "az", &e.a)) continue;
    if (!(e.a.minCoeff() > 0)) {
      rd.err("semi-axes must be > 0");
      continue;
    }
    if (!read_rotation(rd, &e.R)) continue;
    if (!rd.integer("observations", &e.observations)) continue;
    if (has_shape) {
      const std::string s = rd.str("shape");
      if (s != "ellipsoid" && s != "box") {
        rd.err("column 'shape': ellipsoid or box, got '" + s + "'");
        continue;
      }
      e.box = s == "box";
    }
    if (has_constrained) {
      const std::string s = rd.str("constrained");
      if (s != "0" && s != "1") {
        rd.err("column 'constrained': 0 or 1, got '" + s + "'");
        continue;
      }
      e.constrained = s == "1" ? 1 : 0;
    }
    if (has_instance) {
      const std::string s = rd.str("instance");
      if (!s.empty() && !parse_long(s, &e.instance)) {
        rd.err("column 'instance': not an integer: '" + s + "'");
        continue;
      }
    }
    out.push_back(e);
  }
  return true;
}

}  // namespace

bool read_map_csv(const std::string& path, std::vector<EstObject>& out, Diagnostics& diag) {
  return read_est_rows(path, false, out, diag);
}

bool read_map_history_csv(const std::string& path, std::vector<EstObject>& out, Diagnostics& diag) {
  return read_est_rows(path, true, out, diag);
}

}  // namespace objslam::io
