// Priors table parser and validator (paper §III-D). No heap, no exceptions,
// no printf: messages are assembled in a fixed buffer and handed to the
// caller's PriorReportFn with their 1-based line.
#include "objslam/core/frontend/priors.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>

#include "objslam/core/static_vector.hpp"

namespace objslam {

namespace detail {
extern const char kPriors_coco80[];
extern const std::size_t kPriors_coco80_len;
extern const char kPriors_indoor[];
extern const std::size_t kPriors_indoor_len;
extern const char kVocab_coco80[];
extern const std::size_t kVocab_coco80_len;
extern const char kVocab_indoor[];
extern const std::size_t kVocab_indoor_len;
}  // namespace detail

namespace {

constexpr std::size_t kColumns = 5;
constexpr const char* kColumnNames[kColumns] = {"object", "length", "width", "height", "orientation"};

/// A view of part of the input text.
struct Span {
  const char* p = nullptr;
  std::size_t n = 0;
  bool empty() const { return n == 0; }
  bool equals(const char* s) const { return std::strlen(s) == n && std::strncmp(p, s, n) == 0; }
};

bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

Span trim(Span s) {
  while (s.n > 0 && is_blank(s.p[0])) {
    ++s.p;
    --s.n;
  }
  while (s.n > 0 && is_blank(s.p[s.n - 1])) --s.n;
  return s;
}

/// Fixed-size message builder (truncates silently; always zero-terminated).
class Msg {
 public:
  Msg& add(const char* s) { return add(s, std::strlen(s)); }
  Msg& add(const char* s, std::size_t n) {
    for (std::size_t i = 0; i < n && len_ + 1 < sizeof buf_; ++i) buf_[len_++] = s[i];
    buf_[len_] = 0;
    return *this;
  }
  /// A quoted excerpt of input text (at most 40 bytes, then "...").
  Msg& quote(Span s) {
    add("'");
    if (s.n > 40) {
      add(s.p, 40);
      add("...");
    } else {
      add(s.p, s.n);
    }
    return add("'");
  }
  Msg& quote(const char* s) { return quote(Span{s, std::strlen(s)}); }
  Msg& num(long v) {
    char tmp[24];
    std::size_t k = 0;
    unsigned long u = v < 0 ? 0UL - static_cast<unsigned long>(v) : static_cast<unsigned long>(v);
    do {
      tmp[k++] = static_cast<char>('0' + u % 10);
      u /= 10;
    } while (u > 0 && k < sizeof tmp);
    if (v < 0) add("-");
    while (k > 0) add(&tmp[--k], 1);
    return *this;
  }
  const char* c_str() const { return buf_; }

 private:
  char buf_[320] = {};
  std::size_t len_ = 0;
};

/// Counts problems and forwards them to the user's callback.
struct Reporter {
  PriorReportFn fn = nullptr;
  void* ctx = nullptr;
  long count = 0;
  void operator()(long line, const Msg& m) {
    ++count;
    if (fn) fn(ctx, line, m.c_str());
  }
};

/// Calls f(line_number, Span line_without_newline) for every line.
template <typename F>
void for_each_line(const char* text, std::size_t len, F&& f) {
  if (!text) return;
  std::size_t start = 0;
  long line = 1;
  while (start < len) {
    std::size_t end = start;
    while (end < len && text[end] != '\n') ++end;
    f(line, Span{text + start, end - start});
    ++line;
    start = end + 1;
  }
}

bool is_comment_or_blank(Span line) {
  Span t = trim(line);
  return t.empty() || t.p[0] == '#';
}

/// Splits a CSV line into fields (double quotes group, "" is a quote inside
/// quotes; the quotes are not part of the field). Stores up to kMax fields and
/// returns the total count. Fields are trimmed; a quoted field's contents
/// are taken as they are (the caller copies, de-doubling quotes).
struct Fields {
  static constexpr std::size_t kMax = 8;
  std::array<Span, kMax> f{};
  std::array<bool, kMax> quoted{};
  std::size_t count = 0;
  bool unterminated_quote = false;
};

Fields split_fields(Span line) {
  Fields out;
  std::size_t i = 0;
  while (true) {
    std::size_t start = i;
    while (i < line.n && is_blank(line.p[i])) ++i;
    Span field{line.p + start, 0};
    bool quoted = false;
    if (i < line.n && line.p[i] == '"') {
      quoted = true;
      std::size_t q0 = ++i;
      while (i < line.n) {
        if (line.p[i] == '"') {
          if (i + 1 < line.n && line.p[i + 1] == '"') {
            i += 2;
            continue;
          }
          break;
        }
        ++i;
      }
      if (i >= line.n) out.unterminated_quote = true;
      field = Span{line.p + q0, i - q0};
      if (i < line.n) ++i;  // closing quote
      while (i < line.n && line.p[i] != ',') ++i;  // junk after the quote is ignored
    } else {
      while (i < line.n && line.p[i] != ',') ++i;
      field = trim(Span{line.p + start, i - start});
    }
    if (out.count < Fields::kMax) {
      out.f[out.count] = field;
      out.quoted[out.count] = quoted;
    }
    ++out.count;
    if (i >= line.n) break;
    ++i;  // the comma
  }
  return out;
}

/// Copies a field into a Label (de-doubling "" of quoted fields). False if too long.
bool to_label(Span s, bool quoted, Label& out) {
  char buf[cap::kLabelBytes] = {};
  std::size_t k = 0;
  for (std::size_t i = 0; i < s.n; ++i) {
    if (quoted && s.p[i] == '"' && i + 1 < s.n && s.p[i + 1] == '"') ++i;
    if (k + 1 >= sizeof buf) return false;
    buf[k++] = s.p[i];
  }
  buf[k] = 0;
  out.set(buf);
  return true;
}

enum class NumError { kNone, kNotNumber, kNotFinite };

/// The whole field must be a decimal number (no hex, no trailing junk).
NumError parse_number(Span s, double& out) {
  char buf[64];
  if (s.empty() || s.n >= sizeof buf) return NumError::kNotNumber;
  for (std::size_t i = 0; i < s.n; ++i) {
    const char c = s.p[i];
    if (c == 'x' || c == 'X') return NumError::kNotNumber;
    buf[i] = c;
  }
  buf[s.n] = 0;
  char* end = nullptr;
  const double v = std::strtod(buf, &end);
  if (end == buf || *end != 0) return NumError::kNotNumber;
  if (!std::isfinite(v)) return NumError::kNotFinite;
  out = v;
  return NumError::kNone;
}

bool looks_like_header(const Fields& f) {
  if (f.count == 0) return false;
  Label first;
  if (!to_label(f.f[0], f.quoted[0], first)) return false;
  const Label n = normalize_label(first.c_str());
  return std::strcmp(n.c_str(), "object") == 0 || std::strcmp(n.c_str(), "name") == 0 ||
         std::strcmp(n.c_str(), "object name") == 0;
}

bool header_exact(const Fields& f) {
  if (f.count != kColumns) return false;
  for (std::size_t i = 0; i < kColumns; ++i)
    if (!f.f[i].equals(kColumnNames[i])) return false;
  return true;
}

/// One data row as seen by the validator (also rows with bad values).
struct NamedRow {
  Label name;
  long line = 0;
  bool duplicate = false;
};
using NamedRows = StaticVector<NamedRow, cap::kMaxPriorClasses>;

struct ParseOut {
  std::array<ClassPrior, cap::kMaxPriorClasses>* rows;
  std::array<long, cap::kMaxPriorClasses>* lines;
  std::size_t* size;
  NamedRows* names;  // may be nullptr
  PriorsRowFn row_fn = nullptr;
  void* row_ctx = nullptr;
  bool capacity_only = true;
  bool capacity_reported = false;
};

// The three dimension fields of a row: numbers, finite, in (0, 1000] metres.
// Each bad field is reported; false if any was.
bool check_dims(long line, const Fields& f, Reporter& rep, double dims[3]) {
  bool ok = true;
  for (std::size_t c = 1; c <= 3 && c < f.count && c < Fields::kMax; ++c) {
    const Span s = f.f[c];
    const NumError e = parse_number(s, dims[c - 1]);
    if (e == NumError::kNotNumber) {
      rep(line, Msg().add(kColumnNames[c]).add(" ").quote(s).add(" is not a number"));
      ok = false;
    } else if (e == NumError::kNotFinite) {
      rep(line, Msg().add(kColumnNames[c]).add(" ").quote(s).add(" is not a finite number"));
      ok = false;
    } else if (!(dims[c - 1] > 0.0)) {
      rep(line, Msg().add(kColumnNames[c]).add(" ").quote(s).add(" must be > 0 metres"));
      ok = false;
    } else if (dims[c - 1] > kMaxPriorMetres) {
      rep(line, Msg().add(kColumnNames[c]).add(" ").quote(s).add(" exceeds 1000 metres"));
      ok = false;
    }
  }
  return ok;
}

void check_row(long line, const Fields& f, Reporter& rep, ParseOut& out) {
  if (f.unterminated_quote) rep(line, Msg().add("unterminated double quote"));
  if (f.count != kColumns) {
    rep(line, Msg()
                  .add("row has ")
                  .num(static_cast<long>(f.count))
                  .add(" fields, expected 5 (object,length,width,height,orientation)"));
    out.capacity_only = false;
  }
  ClassPrior p;
  bool ok = f.count == kColumns && !f.unterminated_quote;
  // Name.
  Label name;
  bool have_name = false;
  if (f.count >= 1) {
    if (f.f[0].empty()) {
      rep(line, Msg().add("empty object name"));
      ok = false;
    } else if (!to_label(f.f[0], f.quoted[0], name)) {
      rep(line, Msg()
                    .add("object name ")
                    .quote(f.f[0])
                    .add(" is longer than ")
                    .num(static_cast<long>(cap::kLabelBytes - 1))
                    .add(" bytes"));
      ok = false;
    } else {
      have_name = true;
    }
  }
  // Dimensions.
  double dims[3] = {0, 0, 0};
  if (!check_dims(line, f, rep, dims)) ok = false;
  // Orientation code.
  if (f.count >= 5) {
    const Span s = f.f[4];
    if (s.n == 1 && s.p[0] >= '0' && s.p[0] <= '2') {
      p.orientation = static_cast<std::uint8_t>(s.p[0] - '0');
    } else {
      rep(line, Msg().add("orientation ").quote(s).add(" is not 0 (vertical), 1 (horizontal) or 2 (uncertain)"));
      ok = false;
    }
  }
  // Duplicates (after normalisation) among all rows seen so far.
  bool dup = false;
  if (have_name && out.names) {
    const Label n = normalize_label(name.c_str());
    for (const NamedRow& r : *out.names) {
      if (r.duplicate) continue;
      if (normalize_label(r.name.c_str()) == n) {
        rep(line, Msg().add("duplicate object ").quote(name.c_str()).add(" (first on line ").num(r.line).add(")"));
        dup = true;
        ok = false;
        break;
      }
    }
    NamedRow nr;
    nr.name = name;
    nr.line = line;
    nr.duplicate = dup;
    if (!out.names->push_back(nr)) {
      // Capacity is reported below for the table; the name list has the same one.
    }
  }
  if (out.row_fn) out.row_fn(out.row_ctx, line, have_name ? name.c_str() : nullptr, dup);
  if (!ok) {
    out.capacity_only = false;
    return;
  }
  p.name = name;
  p.length = dims[0];
  p.width = dims[1];
  p.height = dims[2];
  if (*out.size >= cap::kMaxPriorClasses) {
    if (!out.capacity_reported)
      rep(line, Msg()
                    .add("more than ")
                    .num(static_cast<long>(cap::kMaxPriorClasses))
                    .add(" objects (cap::kMaxPriorClasses); this and all following rows dropped"));
    out.capacity_reported = true;
    return;
  }
  (*out.rows)[*out.size] = p;
  (*out.lines)[*out.size] = line;
  ++*out.size;
}

Status parse_impl(const char* text, std::size_t len, Reporter& rep, ParseOut& out) {
  *out.size = 0;
  bool seen_header = false;
  for_each_line(text, len, [&](long line, Span l) {
    if (is_comment_or_blank(l)) return;
    const Fields f = split_fields(l);
    if (!seen_header) {
      seen_header = true;
      if (header_exact(f)) return;
      out.capacity_only = false;
      if (looks_like_header(f) || f.count != kColumns) {
        if (f.count != kColumns)
          rep(line, Msg()
                        .add("header has ")
                        .num(static_cast<long>(f.count))
                        .add(" columns, expected 5: ")
                        .add(kPriorsHeader));
        else
          rep(line, Msg().add("header must be exactly '").add(kPriorsHeader).add("'"));
        return;
      }
      rep(line, Msg().add("missing header line '").add(kPriorsHeader).add("'"));
      // fall through: the line is a data row
    }
    check_row(line, f, rep, out);
  });
  if (!seen_header) {
    rep(0, Msg().add("empty table: no header line '").add(kPriorsHeader).add("'"));
    out.capacity_only = false;
  }
  if (rep.count == 0) return Status::kOk;
  return out.capacity_only ? Status::kCapacityExceeded : Status::kParseError;
}

char lower(char c) { return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c; }

}  // namespace

Vec3 ClassPrior::semi_axes_sorted() const {
  double d[3] = {length, width, height};
  std::sort(d, d + 3);
  return Vec3(0.5 * d[0], 0.5 * d[1], 0.5 * d[2]);
}

bool ClassPrior::box_shaped() const {
  // Last word of the (normalised) name: after the last space, or all of it.
  const char* n = name.c_str();
  const char* w = n;
  for (const char* c = n; *c; ++c)
    if (*c == ' ') w = c + 1;
  return std::strcmp(w, "table") == 0 || std::strcmp(w, "desk") == 0;
}

Label normalize_label(const char* s) {
  char buf[cap::kLabelBytes] = {};
  std::size_t k = 0;
  bool pending_space = false;
  for (std::size_t i = 0; s && s[i]; ++i) {
    char c = s[i];
    if (c == '_' || c == '-' || is_blank(c)) {
      pending_space = k > 0;
      continue;
    }
    if (pending_space && k + 1 < sizeof buf) buf[k++] = ' ';
    pending_space = false;
    if (k + 1 < sizeof buf) buf[k++] = lower(c);
  }
  buf[k] = 0;
  return Label(buf);
}

// ---------------------------------------------------------------- PriorsTable

Status PriorsTable::parse_csv(const char* text, std::size_t len, PriorReportFn report, void* ctx) {
  return parse_csv(text, len, report, ctx, nullptr, nullptr);
}

Status PriorsTable::parse_csv(const char* text, std::size_t len, PriorReportFn report, void* ctx, PriorsRowFn row,
                              void* row_ctx) {
  Reporter rep{report, ctx, 0};
  static_assert(cap::kMaxPriorClasses > 0, "priors capacity");
  // Duplicate detection needs the names of all rows; keep them in a local
  // fixed list (stack, sized by the capacity).
  NamedRows names;
  ParseOut out{&rows_, &lines_, &size_, &names};
  out.row_fn = row;
  out.row_ctx = row_ctx;
  return parse_impl(text, len, rep, out);
}

const ClassPrior* PriorsTable::find(const char* label) const {
  if (!label) return nullptr;
  for (std::size_t i = 0; i < size_; ++i)
    if (std::strcmp(rows_[i].name.c_str(), label) == 0) return &rows_[i];
  const Label n = normalize_label(label);
  if (n.empty()) return nullptr;
  for (std::size_t i = 0; i < size_; ++i)
    if (normalize_label(rows_[i].name.c_str()) == n) return &rows_[i];
  return nullptr;
}

namespace {
struct Builtin {
  PriorsTable table;
  Status status = Status::kOk;
};
Builtin& builtin(bool indoor) {
  // Parsed once on first call (function-local statics; static storage, no heap).
  if (indoor) {
    static Builtin b = [] {
      Builtin x;
      x.status = x.table.parse_csv(detail::kPriors_indoor, detail::kPriors_indoor_len, nullptr, nullptr);
      return x;
    }();
    return b;
  }
  static Builtin b = [] {
    Builtin x;
    x.status = x.table.parse_csv(detail::kPriors_coco80, detail::kPriors_coco80_len, nullptr, nullptr);
    return x;
  }();
  return b;
}
}  // namespace

const PriorsTable& PriorsTable::builtin_coco80() { return builtin(false).table; }
const PriorsTable& PriorsTable::builtin_indoor() { return builtin(true).table; }
Status PriorsTable::builtin_status(const char* which) {
  if (which && std::strcmp(which, "coco80") == 0) return builtin(false).status;
  if (which && std::strcmp(which, "indoor") == 0) return builtin(true).status;
  return Status::kNotFound;
}

PriorsData builtin_priors_text(const char* which) {
  if (which && std::strcmp(which, "coco80") == 0) return {detail::kPriors_coco80, detail::kPriors_coco80_len};
  if (which && std::strcmp(which, "indoor") == 0) return {detail::kPriors_indoor, detail::kPriors_indoor_len};
  return {"", 0};
}
PriorsData builtin_vocab_text(const char* which) {
  if (which && std::strcmp(which, "coco80") == 0) return {detail::kVocab_coco80, detail::kVocab_coco80_len};
  if (which && std::strcmp(which, "indoor") == 0) return {detail::kVocab_indoor, detail::kVocab_indoor_len};
  return {"", 0};
}

}  // namespace objslam
