#include "checkpoint.hpp"

#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>

namespace objslam::live {

namespace {

// %.17g: a double printed this way reads back (strtod) to the same bits.
void put(std::string* out, double v) {
  char b[32];
  std::snprintf(b, sizeof b, " %.17g", v);
  *out += b;
}

/// The whitespace-separated fields of a line; the last one keeps its
/// spaces when `rest_from` fields came before it (labels such as
/// "potted plant").
std::vector<std::string> fields(const std::string& line, std::size_t rest_from = SIZE_MAX) {
  std::vector<std::string> f;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && line[i] == ' ') ++i;
    if (i >= line.size()) break;
    if (f.size() == rest_from) {
      f.push_back(line.substr(i));
      break;
    }
    const std::size_t e = line.find(' ', i);
    f.push_back(line.substr(i, e == std::string::npos ? std::string::npos : e - i));
    i = e == std::string::npos ? line.size() : e;
  }
  return f;
}

bool to_double(const std::string& s, double* v) {
  char* end = nullptr;
  *v = std::strtod(s.c_str(), &end);
  return !s.empty() && end && *end == 0;
}
bool to_i64(const std::string& s, std::int64_t* v) {
  char* end = nullptr;
  *v = std::strtoll(s.c_str(), &end, 10);
  return !s.empty() && end && *end == 0;
}
bool to_u64(const std::string& s, std::uint64_t* v) {
  char* end = nullptr;
  *v = std::strtoull(s.c_str(), &end, 10);
  return !s.empty() && s[0] != '-' && end && *end == 0;
}

struct CounterField {
  const char* name;
  std::uint64_t LiveCounters::*field;
};
constexpr CounterField kCounters[] = {
    {"frames", &LiveCounters::frames},
    {"frames_read", &LiveCounters::frames_read},
    {"keyframes", &LiveCounters::keyframes},
    {"frames_without_odometry", &LiveCounters::no_odometry},
    {"odometry_stale", &LiveCounters::odometry_stale},
    {"frames_duplicate", &LiveCounters::duplicates},
    {"frames_out_of_order", &LiveCounters::out_of_order},
    {"frames_dropped_late", &LiveCounters::dropped_late},
    {"camera_stalls", &LiveCounters::camera_stalls},
    {"camera_empty_reads", &LiveCounters::camera_empty_reads},
    {"signals", &LiveCounters::signals},
    {"checkpoints", &LiveCounters::checkpoints},
    {"resumes", &LiveCounters::resumes},
    {"trajectory_decimations", &LiveCounters::decimations},
};

}  // namespace

void append_journal(const JournalFrame& f, std::string* out) {
  char b[64];
  std::snprintf(b, sizeof b, "f %" PRId64 " %d", f.t_ns, f.odom_valid ? 1 : 0);
  *out += b;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) put(out, f.odom.R(r, c));
  for (int k = 0; k < 3; ++k) put(out, f.odom.t(k));
  std::snprintf(b, sizeof b, " %zu\n", f.detections.size());
  *out += b;
  for (const Detection& d : f.detections) {
    *out += "d";
    for (int k = 0; k < 4; ++k) put(out, d.box(k));
    put(out, d.score);
    std::snprintf(b, sizeof b, " %" PRId32 " ", d.instance);
    *out += b;
    *out += d.label.c_str();
    *out += "\n";
  }
}

bool parse_journal(const std::string& text, const std::string& path, std::vector<JournalFrame>* frames,
                   io::Diagnostics& diag) {
  std::istringstream in(text);
  std::string line;
  long n = 0;
  std::size_t dets_left = 0;
  while (std::getline(in, line)) {
    ++n;
    auto bad = [&](const char* why) {
      diag.error(path, n, why);
      return false;
    };
    if (line.empty()) continue;
    if (line[0] == 'f') {
      if (dets_left) return bad("fewer detection lines than the frame line announced");
      const auto f = fields(line);
      JournalFrame j;
      std::int64_t valid = 0;
      std::uint64_t nd = 0;
      if (f.size() != 16 || !to_i64(f[1], &j.t_ns) || !to_i64(f[2], &valid) || valid < 0 || valid > 1 ||
          !to_u64(f[15], &nd))
        return bad("frame line wants: f t_ns valid R(9) t(3) detections");
      j.odom_valid = valid == 1;
      for (int k = 0; k < 12; ++k) {
        double v = 0;
        if (!to_double(f[3 + static_cast<std::size_t>(k)], &v)) return bad("frame line: a pose value is not a number");
        if (k < 9) j.odom.R(k / 3, k % 3) = v;
        else j.odom.t(k - 9) = v;
      }
      if (nd > cap::kMaxDetections) return bad("more detections than the core takes (cap::kMaxDetections)");
      if (!frames->empty() && j.t_ns <= frames->back().t_ns) return bad("frame time stamps must increase");
      dets_left = static_cast<std::size_t>(nd);
      frames->push_back(std::move(j));
    } else if (line[0] == 'd') {
      if (!dets_left) return bad("a detection line without its frame line");
      const auto f = fields(line, 7);
      Detection d;
      std::int64_t inst = 0;
      // An empty label leaves no eighth field.
      bool ok = (f.size() == 7 || f.size() == 8) && to_i64(f[6], &inst);
      for (int k = 0; ok && k < 4; ++k) ok = to_double(f[1 + static_cast<std::size_t>(k)], &d.box(k));
      if (!ok || !to_double(f[5], &d.score)) return bad("detection line wants: d x0 y0 x1 y1 score instance label");
      d.instance = static_cast<std::int32_t>(inst);
      d.label.set(f.size() == 8 ? f[7].c_str() : "");
      frames->back().detections.push_back(d);
      --dets_left;
    } else {
      return bad("unknown line (a journal has 'f' and 'd' lines)");
    }
  }
  if (dets_left) {
    diag.error(path, n, "the file ends inside a frame's detections");
    return false;
  }
  return true;
}

std::string counters_text(const LiveCounters& c) {
  std::string s;
  char b[96];
  for (const CounterField& f : kCounters) {
    std::snprintf(b, sizeof b, "%s %llu\n", f.name, static_cast<unsigned long long>(c.*f.field));
    s += b;
  }
  return s;
}

std::string manifest_text(const Manifest& m) {
  char b[128];
  std::string s = "objslam-live checkpoint 1\ncamera " + m.camera + "\n";
  std::snprintf(b, sizeof b, "segments %llu\njournal_frames %llu\nlast_t_ns %" PRId64 "\ndepth %d\nfingerprint %016llx\n",
                static_cast<unsigned long long>(m.segments), static_cast<unsigned long long>(m.journal_frames),
                m.last_t_ns, m.depth ? 1 : 0, static_cast<unsigned long long>(m.fingerprint));
  s += b;
  s += "intrinsics";
  put(&s, m.K.fx);
  put(&s, m.K.fy);
  put(&s, m.K.cx);
  put(&s, m.K.cy);
  std::snprintf(b, sizeof b, " %d %d\n", m.K.width, m.K.height);
  s += b;
  const std::string c = counters_text(m.counters);
  std::size_t i = 0;
  while (i < c.size()) {  // each counter as "count NAME VALUE"
    const std::size_t e = c.find('\n', i);
    s += "count " + c.substr(i, e - i + 1);
    i = e + 1;
  }
  return s;
}

bool parse_manifest(const std::string& text, const std::string& path, Manifest* m, io::Diagnostics& diag) {
  std::istringstream in(text);
  std::string line;
  long n = 0;
  bool have_version = false, have_segments = false, have_fp = false, have_K = false;
  while (std::getline(in, line)) {
    ++n;
    auto bad = [&](const std::string& why) {
      diag.error(path, n, why);
      return false;
    };
    if (line.empty()) continue;
    if (n == 1) {
      if (line != "objslam-live checkpoint 1") return bad("not an objslam-live checkpoint (version 1)");
      have_version = true;
      continue;
    }
    const auto f = fields(line, line.rfind("camera ", 0) == 0 ? 1 : SIZE_MAX);
    const std::string& key = f[0];
    std::int64_t i64 = 0;
    if (key == "camera" && f.size() == 2) {
      m->camera = f[1];
    } else if (key == "segments" && f.size() == 2 && to_u64(f[1], &m->segments)) {
      have_segments = true;
    } else if (key == "journal_frames" && f.size() == 2 && to_u64(f[1], &m->journal_frames)) {
    } else if (key == "last_t_ns" && f.size() == 2 && to_i64(f[1], &m->last_t_ns)) {
    } else if (key == "depth" && f.size() == 2 && to_i64(f[1], &i64) && (i64 == 0 || i64 == 1)) {
      m->depth = i64 == 1;
    } else if (key == "fingerprint" && f.size() == 2 && f[1].size() == 16 &&
               f[1].find_first_not_of("0123456789abcdef") == std::string::npos) {
      m->fingerprint = std::strtoull(f[1].c_str(), nullptr, 16);
      have_fp = true;
    } else if (key == "intrinsics" && f.size() == 7) {
      std::int64_t w = 0, h = 0;
      if (!to_double(f[1], &m->K.fx) || !to_double(f[2], &m->K.fy) || !to_double(f[3], &m->K.cx) ||
          !to_double(f[4], &m->K.cy) || !to_i64(f[5], &w) || !to_i64(f[6], &h))
        return bad("intrinsics wants: fx fy cx cy width height");
      m->K.width = static_cast<int>(w);
      m->K.height = static_cast<int>(h);
      have_K = true;
    } else if (key == "count" && f.size() == 3) {
      const CounterField* cf = nullptr;
      for (const CounterField& c : kCounters)
        if (f[1] == c.name) cf = &c;
      if (!cf || !to_u64(f[2], &(m->counters.*cf->field))) return bad("unknown counter or bad value: " + line);
    } else {
      return bad("unknown or malformed line: " + line);
    }
  }
  if (!have_version || !have_segments || !have_fp || !have_K) {
    diag.error(path, 0, "incomplete checkpoint manifest (version, segments, fingerprint and intrinsics are required)");
    return false;
  }
  return true;
}

std::string segment_name(std::uint64_t k) {
  char b[32];
  std::snprintf(b, sizeof b, "journal-%06llu.txt", static_cast<unsigned long long>(k));
  return b;
}

}  // namespace objslam::live
