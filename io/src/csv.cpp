// Text-file helpers (see csv.hpp).
#include "objslam/io/csv.hpp"

#include <dirent.h>
#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <limits>

namespace objslam::io {

bool read_text_file(const std::string& path, std::string& out, Diagnostics& diag, bool required) {
  out.clear();
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) {
    if (required) diag.error(path, 0, std::string("cannot open: ") + std::strerror(errno));
    return false;
  }
  char buf[1 << 16];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) out.append(buf, n);
  const bool bad = std::ferror(f) != 0;
  std::fclose(f);
  if (bad) {
    diag.error(path, 0, "read error");
    return false;
  }
  return true;
}

std::vector<TextLine> split_lines(const std::string& text) {
  std::vector<TextLine> lines;
  std::size_t start = 0;
  long number = 1;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    std::size_t len = end - start;
    if (len > 0 && text[start + len - 1] == '\r') --len;
    lines.push_back({number++, text.substr(start, len)});
    start = end + 1;
  }
  return lines;
}

bool path_exists(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0;
}

bool is_directory(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

std::string join_path(const std::string& dir, const std::string& name) {
  if (dir.empty() || (!name.empty() && name[0] == '/')) return name;
  if (dir.back() == '/') return dir + name;
  return dir + "/" + name;
}

std::string path_filename(const std::string& path) {
  std::string p = path;
  while (p.size() > 1 && p.back() == '/') p.pop_back();
  const std::size_t slash = p.rfind('/');
  return slash == std::string::npos ? p : p.substr(slash + 1);
}

std::string path_stem(const std::string& path) {
  const std::string f = path_filename(path);
  const std::size_t dot = f.rfind('.');
  return (dot == std::string::npos || dot == 0) ? f : f.substr(0, dot);
}

std::vector<std::string> list_files(const std::string& dir, const std::string& suffix) {
  std::vector<std::string> names;
  DIR* d = ::opendir(dir.c_str());
  if (!d) return names;
  while (const dirent* e = ::readdir(d)) {
    const std::string n = e->d_name;
    if (n == "." || n == "..") continue;
    if (n.size() < suffix.size() || n.compare(n.size() - suffix.size(), suffix.size(), suffix) != 0) continue;
    struct stat st;
    if (::stat(join_path(dir, n).c_str(), &st) == 0 && S_ISREG(st.st_mode)) names.push_back(n);
  }
  ::closedir(d);
  std::sort(names.begin(), names.end());
  return names;
}

static bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f'; }

std::string trim(const std::string& s) {
  std::size_t b = 0, e = s.size();
  while (b < e && is_blank(s[b])) ++b;
  while (e > b && is_blank(s[e - 1])) --e;
  return s.substr(b, e - b);
}

bool is_blank_or_comment(const std::string& line) {
  for (char c : line) {
    if (is_blank(c)) continue;
    return c == '#';
  }
  return true;
}

std::vector<std::string> split_ws(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : line) {
    if (is_blank(c) || c == ',') {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
    } else {
      cur.push_back(c);
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

std::vector<std::string> split_csv(const std::string& line, bool* ok) {
  std::vector<std::string> out;
  if (ok) *ok = true;
  std::string cur;
  bool quoted_field = false;
  std::size_t i = 0;
  const std::size_t n = line.size();
  while (true) {
    // one field
    cur.clear();
    quoted_field = false;
    while (i < n && (line[i] == ' ' || line[i] == '\t')) ++i;
    if (i < n && line[i] == '"') {
      quoted_field = true;
      ++i;
      bool closed = false;
      while (i < n) {
        if (line[i] == '"') {
          if (i + 1 < n && line[i + 1] == '"') {
            cur.push_back('"');
            i += 2;
            continue;
          }
          ++i;
          closed = true;
          break;
        }
        cur.push_back(line[i++]);
      }
      if (!closed && ok) *ok = false;
      while (i < n && line[i] != ',') {
        if (!is_blank(line[i]) && ok) *ok = false;  // junk after the closing quote
        ++i;
      }
    } else {
      while (i < n && line[i] != ',') cur.push_back(line[i++]);
    }
    out.push_back(quoted_field ? cur : trim(cur));
    if (i >= n) break;
    ++i;  // the comma
  }
  return out;
}

std::string csv_quote(const std::string& field) {
  const bool need = field.find_first_of(",\"\n\r") != std::string::npos ||
                    (!field.empty() && (is_blank(field.front()) || is_blank(field.back())));
  if (!need) return field;
  std::string o = "\"";
  for (char c : field) {
    if (c == '"') o.push_back('"');
    o.push_back(c);
  }
  o.push_back('"');
  return o;
}

bool parse_double(const std::string& s, double& v) {
  const char* b = s.data();
  const char* e = b + s.size();
  if (b != e && *b == '+') ++b;
  if (b == e) return false;
  // from_chars accepts "nan"/"inf" spellings: reject them (and any letter
  // start) explicitly so that the message is "not a finite number".
  double x = 0;
  auto r = std::from_chars(b, e, x, std::chars_format::general);
  if (r.ec != std::errc() || r.ptr != e) return false;
  if (!std::isfinite(x)) return false;
  v = x;
  return true;
}

bool parse_int(const std::string& s, int& v) {
  const char* b = s.data();
  const char* e = b + s.size();
  if (b != e && *b == '+') ++b;
  if (b == e) return false;
  int x = 0;
  auto r = std::from_chars(b, e, x, 10);
  if (r.ec != std::errc() || r.ptr != e) return false;
  v = x;
  return true;
}

bool parse_timestamp_ns(const std::string& s, std::int64_t& t_ns) {
  std::size_t i = 0;
  const std::size_t n = s.size();
  if (i < n && s[i] == '+') ++i;
  std::int64_t sec = 0;
  std::size_t int_digits = 0;
  while (i < n && s[i] >= '0' && s[i] <= '9') {
    if (sec > 9'000'000'000LL) return false;  // > ~285 years in ns overflows below
    sec = sec * 10 + (s[i] - '0');
    ++i;
    ++int_digits;
  }
  std::int64_t frac = 0;
  std::size_t frac_digits = 0;
  bool round_up = false;
  if (i < n && s[i] == '.') {
    ++i;
    while (i < n && s[i] >= '0' && s[i] <= '9') {
      if (frac_digits < 9) {
        frac = frac * 10 + (s[i] - '0');
      } else if (frac_digits == 9) {
        round_up = s[i] >= '5';
      }
      ++frac_digits;
      ++i;
    }
  }
  if (int_digits + frac_digits == 0) return false;
  if (i != n) {
    // An exponent or anything else: the exact path does not apply.
    if (s[i] != 'e' && s[i] != 'E') return false;
    double x = 0;
    if (!parse_double(s, x) || x < 0 || x > 9.0e9) return false;
    t_ns = static_cast<std::int64_t>(std::llround(x * 1e9));
    return true;
  }
  for (std::size_t k = frac_digits; k < 9; ++k) frac *= 10;
  if (sec > 9'000'000'000LL) return false;
  t_ns = sec * 1'000'000'000LL + frac + (round_up ? 1 : 0);
  return true;
}

std::string format_timestamp(std::int64_t t_ns) {
  const bool neg = t_ns < 0;
  // round to microseconds, half away from zero, in integers
  std::uint64_t a = neg ? static_cast<std::uint64_t>(-(t_ns + 1)) + 1u : static_cast<std::uint64_t>(t_ns);
  const std::uint64_t us = (a + 500u) / 1000u;
  char buf[48];
  std::snprintf(buf, sizeof buf, "%s%llu.%06llu", neg ? "-" : "", static_cast<unsigned long long>(us / 1000000u),
                static_cast<unsigned long long>(us % 1000000u));
  return buf;
}

std::string utc_now(const char* format) {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[64];
  if (std::strftime(buf, sizeof buf, format, &tm) == 0) return std::string();
  return buf;
}

bool CsvTable::parse(const std::string& text, const std::string& file, const std::vector<std::string>& required,
                     const std::vector<std::string>& optional, Diagnostics& diag) {
  header_.clear();
  rows_.clear();
  header_line_ = 0;
  const auto lines = split_lines(text);
  std::size_t k = 0;
  for (; k < lines.size(); ++k) {
    if (!is_blank_or_comment(lines[k].text)) break;
  }
  if (k == lines.size()) {
    diag.error(file, 0, "empty file: no header line");
    return false;
  }
  header_line_ = lines[k].number;
  bool ok = true;
  header_ = split_csv(lines[k].text, &ok);
  if (!ok) {
    diag.error(file, header_line_, "malformed header (unterminated quote)");
    header_.clear();
    return false;
  }
  for (std::size_t a = 0; a < header_.size(); ++a) {
    for (std::size_t b = 0; b < a; ++b) {
      if (header_[a] == header_[b]) {
        diag.error(file, header_line_, "column '" + header_[a] + "' appears twice in the header");
        return false;
      }
    }
  }
  std::string missing;
  for (const auto& r : required) {
    if (column(r) < 0) missing += (missing.empty() ? "" : ", ") + r;
  }
  if (!missing.empty()) {
    std::string expected;
    for (const auto& r : required) expected += (expected.empty() ? "" : ",") + r;
    diag.error(file, header_line_, "header lacks column(s) " + missing + " (expected header " + expected + ")");
    return false;
  }
  for (const auto& h : header_) {
    const bool known = std::find(required.begin(), required.end(), h) != required.end() ||
                       std::find(optional.begin(), optional.end(), h) != optional.end();
    if (!known) diag.warning(file, header_line_, "unknown column '" + h + "' ignored");
  }
  for (++k; k < lines.size(); ++k) {
    const auto& l = lines[k];
    if (is_blank_or_comment(l.text)) continue;
    bool rok = true;
    Row row;
    row.line = l.number;
    row.fields = split_csv(l.text, &rok);
    if (!rok) {
      diag.warning(file, l.number, "malformed quoted field; line skipped");
      continue;
    }
    if (row.fields.size() != header_.size()) {
      diag.warning(file, l.number,
                   "expected " + std::to_string(header_.size()) + " fields, got " + std::to_string(row.fields.size()) +
                       "; line skipped");
      continue;
    }
    rows_.push_back(std::move(row));
  }
  return true;
}

int CsvTable::column(const std::string& name) const {
  for (std::size_t i = 0; i < header_.size(); ++i) {
    if (header_[i] == name) return static_cast<int>(i);
  }
  return -1;
}

bool csv_double(const CsvTable& t, const CsvTable::Row& row, const std::string& col, const std::string& file,
                Diagnostics& diag, double& v) {
  const int c = t.column(col);
  if (c < 0) return false;
  const std::string& s = row.fields[static_cast<std::size_t>(c)];
  if (!parse_double(s, v)) {
    diag.warning(file, row.line, "column '" + col + "': '" + s + "' is not a finite number; line skipped");
    return false;
  }
  return true;
}

bool csv_int(const CsvTable& t, const CsvTable::Row& row, const std::string& col, const std::string& file,
             Diagnostics& diag, int& v) {
  const int c = t.column(col);
  if (c < 0) return false;
  const std::string& s = row.fields[static_cast<std::size_t>(c)];
  if (!parse_int(s, v)) {
    diag.warning(file, row.line, "column '" + col + "': '" + s + "' is not an integer; line skipped");
    return false;
  }
  return true;
}

}  // namespace objslam::io
