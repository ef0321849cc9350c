// TUM RGB-D text formats (see tum.hpp).
#include "objslam/io/tum.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <tuple>

#include "objslam/io/csv.hpp"

namespace objslam::io {
namespace {

/// Shared line loop: splits, checks the count, parses the timestamp, checks
/// ordering; `fn(fields, line)` parses the rest and returns false to skip.
template <typename Fn>
void for_each_timed_line(const std::string& text, const std::string& file, std::size_t nfields, const char* what,
                         Diagnostics& diag, Fn fn) {
  bool have_prev = false;
  std::int64_t prev = 0;
  long prev_line = 0;
  for (const auto& l : split_lines(text)) {
    if (is_blank_or_comment(l.text)) continue;
    const auto f = split_ws(l.text);
    if (f.size() != nfields) {
      diag.warning(file, l.number,
                   "expected " + std::to_string(nfields) + " fields (" + what + "), got " + std::to_string(f.size()) +
                       "; line skipped");
      continue;
    }
    std::int64_t t = 0;
    if (!parse_timestamp_ns(f[0], t)) {
      diag.warning(file, l.number, "timestamp '" + f[0] + "' is not a valid time in seconds; line skipped");
      continue;
    }
    if (have_prev && t == prev) {
      diag.warning(file, l.number,
                   "duplicated timestamp " + f[0] + " (first at line " + std::to_string(prev_line) + "); line skipped");
      continue;
    }
    if (have_prev && t < prev) {
      diag.warning(file, l.number,
                   "timestamp " + f[0] + " out of order (previous " + format_timestamp(prev) + " at line " +
                       std::to_string(prev_line) + "); line skipped");
      continue;
    }
    if (!fn(f, l.number, t)) continue;
    have_prev = true;
    prev = t;
    prev_line = l.number;
  }
}

bool parse_numbers(const std::vector<std::string>& f, std::size_t first, double* out, const std::string& file,
                   long line, Diagnostics& diag) {
  for (std::size_t i = first; i < f.size(); ++i) {
    if (!parse_double(f[i], out[i - first])) {
      diag.warning(file, line,
                   "field " + std::to_string(i + 1) + ": '" + f[i] + "' is not a finite number; line skipped");
      return false;
    }
  }
  return true;
}

/// Reads the file at `path` and hands its text to `parse` (false when the
/// file cannot be read).
template <typename Row, typename Parse>
bool read_then_parse(const std::string& path, std::vector<Row>& out, Diagnostics& diag, Parse parse) {
  std::string text;
  if (!read_text_file(path, text, diag)) return false;
  return parse(text, path, out, diag);
}

}  // namespace

bool pose_from_tum(const double f[7], Pose& out) {
  Eigen::Quaterniond q(f[6], f[3], f[4], f[5]);  // (w, x, y, z)
  const double n = q.norm();
  if (!(n > 1e-6) || !std::isfinite(n)) return false;
  q.coeffs() /= n;
  out.R = q.toRotationMatrix();
  out.t = Vec3(f[0], f[1], f[2]);
  return true;
}

void pose_to_tum(const Pose& p, double f[7]) {
  Eigen::Quaterniond q(p.R);
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  f[0] = p.t.x();
  f[1] = p.t.y();
  f[2] = p.t.z();
  f[3] = q.x();
  f[4] = q.y();
  f[5] = q.z();
  f[6] = q.w();
}

bool parse_tum_list(const std::string& text, const std::string& file, std::vector<TimedPath>& out, Diagnostics& diag) {
  for_each_timed_line(text, file, 2, "timestamp path", diag,
                      [&](const std::vector<std::string>& f, long line, std::int64_t t) {
                        out.push_back({t, f[1], line});
                        return true;
                      });
  return true;
}

bool parse_tum_fields(const std::string& text, const std::string& file, std::vector<TumFields>& out,
                      Diagnostics& diag) {
  for_each_timed_line(text, file, 8, "timestamp tx ty tz qx qy qz qw", diag,
                      [&](const std::vector<std::string>& f, long line, std::int64_t t) {
                        TumFields r;
                        if (!parse_numbers(f, 1, r.v, file, line, diag)) return false;
                        Pose unused;
                        if (!pose_from_tum(r.v, unused)) {
                          diag.warning(file, line, "zero quaternion; line skipped");
                          return false;
                        }
                        r.t_ns = t;
                        // The decimal text as a double (exact stamps are t_ns);
                        // parse_timestamp_ns accepted it, so it is a number.
                        if (!parse_double(f[0], r.t_s)) r.t_s = static_cast<double>(t) * 1e-9;
                        r.line = line;
                        out.push_back(r);
                        return true;
                      });
  return true;
}

bool parse_tum_trajectory(const std::string& text, const std::string& file, std::vector<TimedPose>& out,
                          Diagnostics& diag) {
  std::vector<TumFields> rows;
  parse_tum_fields(text, file, rows, diag);
  for (const auto& r : rows) {
    TimedPose p;
    p.t_ns = r.t_ns;
    p.line = r.line;
    pose_from_tum(r.v, p.pose);
    out.push_back(p);
  }
  return true;
}

bool parse_tum_vec3(const std::string& text, const std::string& file, std::vector<TimedVec3>& out, Diagnostics& diag) {
  for_each_timed_line(text, file, 4, "timestamp x y z", diag,
                      [&](const std::vector<std::string>& f, long line, std::int64_t t) {
                        double v[3];
                        if (!parse_numbers(f, 1, v, file, line, diag)) return false;
                        out.push_back({t, Vec3(v[0], v[1], v[2]), line});
                        return true;
                      });
  return true;
}

bool parse_tum_associations(const std::string& text, const std::string& file, std::vector<TimedAssociation>& out,
                            Diagnostics& diag) {
  for_each_timed_line(text, file, 4, "t_rgb rgb_path t_depth depth_path", diag,
                      [&](const std::vector<std::string>& f, long line, std::int64_t t) {
                        TimedAssociation a;
                        if (!parse_timestamp_ns(f[2], a.t_depth_ns)) {
                          diag.warning(file, line,
                                       "depth timestamp '" + f[2] + "' is not a valid time in seconds; line skipped");
                          return false;
                        }
                        a.t_rgb_ns = t;
                        a.rgb = f[1];
                        a.depth = f[3];
                        a.line = line;
                        out.push_back(a);
                        return true;
                      });
  return true;
}

bool read_tum_list(const std::string& path, std::vector<TimedPath>& out, Diagnostics& diag) {
  return read_then_parse(path, out, diag, parse_tum_list);
}
bool read_tum_trajectory(const std::string& path, std::vector<TimedPose>& out, Diagnostics& diag) {
  return read_then_parse(path, out, diag, parse_tum_trajectory);
}
bool read_tum_fields(const std::string& path, std::vector<TumFields>& out, Diagnostics& diag) {
  return read_then_parse(path, out, diag, parse_tum_fields);
}
bool read_tum_vec3(const std::string& path, std::vector<TimedVec3>& out, Diagnostics& diag) {
  return read_then_parse(path, out, diag, parse_tum_vec3);
}

bool read_tum_associations(const std::string& path, std::vector<TimedAssociation>& out, Diagnostics& diag) {
  return read_then_parse(path, out, diag, parse_tum_associations);
}

std::vector<std::pair<std::size_t, std::size_t>> associate(const std::vector<std::int64_t>& a,
                                                           const std::vector<std::int64_t>& b,
                                                           std::int64_t max_diff_ns, std::int64_t offset_ns) {
  // Candidates via b sorted by value (a window per element of a), instead of
  // associate.py's all-pairs loop; the greedy order is the same.
  std::vector<std::size_t> bo(b.size());
  for (std::size_t j = 0; j < b.size(); ++j) bo[j] = j;
  std::stable_sort(bo.begin(), bo.end(), [&](std::size_t x, std::size_t y) { return b[x] < b[y]; });
  std::vector<std::tuple<std::int64_t, std::int64_t, std::int64_t, std::size_t, std::size_t>> cand;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const std::int64_t lo = a[i] - offset_ns - max_diff_ns;  // strict bounds checked below
    auto it = std::lower_bound(bo.begin(), bo.end(), lo, [&](std::size_t j, std::int64_t v) { return b[j] < v; });
    for (; it != bo.end(); ++it) {
      const std::size_t j = *it;
      const std::int64_t d = a[i] - (b[j] + offset_ns);
      if (d <= -max_diff_ns) break;
      const std::int64_t ad = d < 0 ? -d : d;
      if (ad < max_diff_ns) cand.emplace_back(ad, a[i], b[j], i, j);
    }
  }
  std::sort(cand.begin(), cand.end());
  std::vector<char> used_a(a.size(), 0), used_b(b.size(), 0);
  std::vector<std::pair<std::size_t, std::size_t>> m;
  for (const auto& c : cand) {
    const std::size_t i = std::get<3>(c), j = std::get<4>(c);
    if (used_a[i] || used_b[j]) continue;
    used_a[i] = used_b[j] = 1;
    m.emplace_back(i, j);
  }
  std::sort(m.begin(), m.end(), [&](const auto& x, const auto& y) {
    return a[x.first] != a[y.first] ? a[x.first] < a[y.first] : x.first < y.first;
  });
  return m;
}

long nearest_index(const std::vector<std::int64_t>& sorted, std::int64_t t, std::int64_t max_diff_ns) {
  auto it = std::lower_bound(sorted.begin(), sorted.end(), t);
  long best = -1;
  std::int64_t bd = 0;
  if (it != sorted.begin()) {
    const auto k = static_cast<long>(it - sorted.begin()) - 1;
    bd = t - sorted[static_cast<std::size_t>(k)];
    best = k;
  }
  if (it != sorted.end()) {
    const std::int64_t d = *it - t;
    if (best < 0 || d < bd) {
      best = static_cast<long>(it - sorted.begin());
      bd = d;
    }
  }
  if (best < 0 || bd > max_diff_ns) return -1;
  return best;
}

}  // namespace objslam::io
