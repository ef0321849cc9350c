#include "objslam/apps/checkpoint.hpp"

#include <cerrno>
#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>

#include <sys/stat.h>
#include <unistd.h>

#include "objslam/core/pipeline/system.hpp"
#include "objslam/io/atomic_file.hpp"
#include "objslam/io/csv.hpp"

namespace objslam::checkpoint {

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
  if (f.accel_valid) {
    *out += "a";
    for (int k = 0; k < 3; ++k) put(out, f.accel(k));
    *out += "\n";
  }
  if (f.finish_after) *out += "F\n";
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
    } else if (line[0] == 'a') {
      const auto f = fields(line);
      if (frames->empty() || dets_left) return bad("an accelerometer line not after its frame's detections");
      bool ok = f.size() == 4;
      for (int k = 0; ok && k < 3; ++k) ok = to_double(f[1 + static_cast<std::size_t>(k)], &frames->back().accel(k));
      if (!ok) return bad("accelerometer line wants: a x y z");
      frames->back().accel_valid = true;
    } else if (line == "F") {
      // May open a segment: the finish followed the previous segment's last frame.
      if (frames->empty() || dets_left) return bad("a finish line not after a frame");
      frames->back().finish_after = true;
    } else {
      return bad("unknown line (a journal has 'f', 'd', 'a' and 'F' lines)");
    }
  }
  if (dets_left) {
    diag.error(path, n, "the file ends inside a frame's detections");
    return false;
  }
  return true;
}

std::string manifest_text(const Manifest& m) {
  char b[128];
  std::string s = m.program + " checkpoint 1\ncamera " + m.camera + "\n";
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
  for (const auto& [name, value] : m.counts) {
    std::snprintf(b, sizeof b, " %llu\n", static_cast<unsigned long long>(value));
    s += "count " + name + b;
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
      if (line != m->program + " checkpoint 1") return bad("not an " + m->program + " checkpoint (version 1)");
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
      std::uint64_t v = 0;
      if (!to_u64(f[2], &v)) return bad("bad counter value: " + line);
      m->counts.emplace_back(f[1], v);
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

std::string depth_segment_name(std::uint64_t k) {
  char b[32];
  std::snprintf(b, sizeof b, "depth-%06llu.bin", static_cast<unsigned long long>(k));
  return b;
}

namespace {
struct Fnv {
  std::uint64_t h = 1469598103934665603ull;
  void bytes(const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
  }
  template <class M>
  void doubles(const M& m) {  // element by element: the bits, not a padded struct
    for (Eigen::Index i = 0; i < m.size(); ++i) {
      const double v = m.data()[i];
      bytes(&v, sizeof v);
    }
  }
};

std::size_t pixel_bytes(DepthView::Kind k) {
  return k == DepthView::Kind::kMetresF32 ? sizeof(float) : k == DepthView::Kind::kRawU16 ? sizeof(std::uint16_t) : 0;
}

/// One depth image of a depth segment: a text line "D t_ns kind width height
/// metres_per_unit bytes", then the rows, packed.
void append_depth(std::int64_t t_ns, const DepthView& d, std::string* out) {
  const std::size_t row = static_cast<std::size_t>(d.width) * pixel_bytes(d.kind);
  char b[160];
  std::snprintf(b, sizeof b, "D %" PRId64 " %d %d %d %.17g %zu\n", t_ns, static_cast<int>(d.kind), d.width, d.height,
                d.metres_per_unit, row * static_cast<std::size_t>(d.height));
  *out += b;
  for (int v = 0; v < d.height; ++v)
    out->append(static_cast<const char*>(d.data) + static_cast<std::size_t>(v) * d.stride_bytes, row);
}

bool parse_depth(const std::string& data, const std::string& path, std::vector<DepthFrame>* out, io::Diagnostics& diag) {
  std::size_t i = 0;
  while (i < data.size()) {
    const std::size_t e = data.find('\n', i);
    DepthFrame f;
    int kind = 0;
    std::size_t n = 0;
    long long t = 0;
    if (e == std::string::npos ||
        std::sscanf(data.substr(i, e - i).c_str(), "D %lld %d %d %d %lf %zu", &t, &kind, &f.width, &f.height,
                    &f.metres_per_unit, &n) != 6 ||
        kind < 1 || kind > 2 || f.width <= 0 || f.height <= 0) {
      diag.error(path, 0, "bad depth image header at byte " + std::to_string(i));
      return false;
    }
    f.t_ns = t;
    f.kind = static_cast<DepthView::Kind>(kind);
    if (n != static_cast<std::size_t>(f.width) * static_cast<std::size_t>(f.height) * pixel_bytes(f.kind) ||
        e + 1 + n > data.size()) {
      diag.error(path, 0, "depth image at byte " + std::to_string(i) + ": the size does not match, or the file ends");
      return false;
    }
    f.bytes = data.substr(e + 1, n);
    out->push_back(std::move(f));
    i = e + 1 + n;
  }
  return true;
}
}  // namespace

DepthView DepthFrame::view() const {
  DepthView d;
  d.kind = kind;
  d.data = bytes.data();
  d.width = width;
  d.height = height;
  d.stride_bytes = static_cast<std::size_t>(width) * pixel_bytes(kind);
  d.metres_per_unit = metres_per_unit;
  return d;
}

std::uint64_t fingerprint(const System& sys) {
  Fnv f;
  for (std::size_t i = 0; i < sys.num_landmarks(); ++i) {
    LandmarkInfo l;
    if (!sys.landmark(i, &l)) continue;
    f.bytes(&l.id, sizeof l.id);
    f.bytes(l.label.c_str(), std::strlen(l.label.c_str()));
    f.bytes(&l.observations, sizeof l.observations);
    const unsigned char confirmed = l.confirmed ? 1 : 0;
    f.bytes(&confirmed, 1);
    f.doubles(l.q.R);
    f.doubles(l.q.t);
    f.doubles(l.q.s);
  }
  const Pose p = sys.current_pose();
  f.doubles(p.R);
  f.doubles(p.t);
  const std::uint64_t n[2] = {sys.counters().frames, sys.counters().keyframes};
  f.bytes(n, sizeof n);
  return f.h;
}

void Journal::add(const JournalFrame& f, const DepthView* depth) {
  append_journal(f, &pending_);
  ++pending_frames_;
  if (depth && depth->valid() && pixel_bytes(depth->kind) > 0) append_depth(f.t_ns, *depth, &pending_depth_);
}

void Journal::add_finish() {
  if (frames() > 0) pending_ += "F\n";
}

bool Journal::write_segment(io::Diagnostics& diag) {
  if (::mkdir(dir_.c_str(), 0755) != 0 && errno != EEXIST) {
    diag.error(dir_, 0, std::string("cannot create: ") + std::strerror(errno));
    return false;
  }
  if (pending_.empty()) return true;
  // The depth first: a segment whose depth is missing would replay other maps.
  const std::string dpath = dir_ + "/" + depth_segment_name(segments_ + 1);
  if (!pending_depth_.empty() && !io::write_file_atomic(dpath, pending_depth_, diag)) return false;
  // A segment without depth: no depth file of an earlier journal in this folder may stand for it.
  if (pending_depth_.empty() && ::unlink(dpath.c_str()) != 0 && errno != ENOENT) {
    diag.error(dpath, 0, std::string("cannot remove: ") + std::strerror(errno));
    return false;
  }
  if (!io::write_file_atomic(dir_ + "/" + segment_name(segments_ + 1), pending_, diag)) return false;
  ++segments_;
  journal_frames_ += pending_frames_;
  pending_.clear();
  pending_depth_.clear();
  pending_frames_ = 0;
  return true;
}

bool Journal::commit(Manifest m, io::Diagnostics& diag) {
  m.segments = segments_;
  m.journal_frames = journal_frames_;
  return io::write_file_atomic(manifest_path(), manifest_text(m), diag);
}

bool Journal::load(Manifest* m, std::vector<JournalFrame>* frames, io::Diagnostics& diag, std::vector<DepthFrame>* depth) {
  const std::string mpath = manifest_path();
  std::string text;
  if (!io::read_text_file(mpath, text, diag) || !parse_manifest(text, mpath, m, diag)) return false;
  for (std::uint64_t k = 1; k <= m->segments; ++k) {
    const std::string path = dir_ + "/" + segment_name(k);
    if (!io::read_text_file(path, text, diag) || !parse_journal(text, path, frames, diag)) return false;
    if (!depth) continue;
    const std::string dpath = dir_ + "/" + depth_segment_name(k);
    struct stat st {};
    if (::stat(dpath.c_str(), &st) != 0) continue;  // no frame of the segment had depth
    if (!io::read_text_file(dpath, text, diag) || !parse_depth(text, dpath, depth, diag)) return false;
  }
  if (frames->size() != m->journal_frames) {
    diag.error(mpath, 0, std::to_string(frames->size()) + " journalled frames, the manifest says " +
                             std::to_string(m->journal_frames));
    return false;
  }
  segments_ = m->segments;
  journal_frames_ = m->journal_frames;
  discard_pending();
  return true;
}

void Journal::discard_pending() {
  pending_.clear();
  pending_depth_.clear();
  pending_frames_ = 0;
}

void Journal::restart() {
  discard_pending();
  segments_ = journal_frames_ = 0;
}

}  // namespace objslam::checkpoint
