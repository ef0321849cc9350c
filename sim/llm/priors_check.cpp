// The prompt, the vocabulary and the check of an answer against it (see
// priors_check.hpp). The table itself is parsed by core's PriorsTable; its
// problems come first, with the words core gives them.
#include "objslam/sim/priors_check.hpp"

#include <cstring>
#include <memory>

#include "objslam/core/capacity.hpp"

namespace objslam::sim {
namespace {

bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

std::string trim(const std::string& s) {
  std::size_t a = 0, b = s.size();
  while (a < b && is_blank(s[a])) ++a;
  while (b > a && is_blank(s[b - 1])) --b;
  return s.substr(a, b - a);
}

/// A quoted excerpt: at most 40 bytes, then "...".
std::string quote(const std::string& s) { return "'" + (s.size() > 40 ? s.substr(0, 40) + "..." : s) + "'"; }

/// Counts problems and forwards them to the caller's function.
struct Reporter {
  PriorReportFn fn = nullptr;
  void* ctx = nullptr;
  long count = 0;
  void operator()(long line, const std::string& message) {
    ++count;
    if (fn) fn(ctx, line, message.c_str());
  }
};
void forward(void* ctx, long line, const char* message) { (*static_cast<Reporter*>(ctx))(line, message); }
/// Vocabulary problems, as line-0 problems "vocabulary line N: ...".
void forward_vocab(void* ctx, long line, const char* message) {
  (*static_cast<Reporter*>(ctx))(0, "vocabulary line " + std::to_string(line) + ": " + message);
}

/// A data row of the answer with a name (core's parser keeps as many as a
/// table holds: cap::kMaxPriorClasses).
struct NamedRow {
  std::string name;
  long line = 0;
  bool duplicate = false;
};
struct AnswerRows {
  std::vector<NamedRow> named;
  long data_rows = 0;
};
void collect_row(void* ctx, long line, const char* name, bool duplicate) {
  auto* rows = static_cast<AnswerRows*>(ctx);
  ++rows->data_rows;
  if (name && rows->named.size() < cap::kMaxPriorClasses) rows->named.push_back({name, line, duplicate});
}

bool same_normalized(const std::string& a, const std::string& b) {
  return normalize_label(a.c_str()) == normalize_label(b.c_str());
}

/// The vocabulary's names matched to the answer's rows: exact names first,
/// then an unknown row to a missing name of the same normalised form, then
/// to the missing name at its position ("did you mean"). What is left
/// unmatched is reported.
void match_rows(const AnswerRows& rows, const Vocabulary& voc, Reporter& rep) {
  const std::vector<NamedRow>& names = rows.named;
  std::vector<long> matched_line(voc.size(), 0);  // 0 = missing
  std::vector<char> unknown(names.size(), 0);
  for (std::size_t r = 0; r < names.size(); ++r) {
    if (names[r].duplicate) continue;
    const std::size_t v = voc.index_of(names[r].name);
    if (v < voc.size() && matched_line[v] == 0) {
      matched_line[v] = names[r].line;
    } else if (v >= voc.size()) {
      unknown[r] = 1;
    }
  }
  for (int pass = 0; pass < 2; ++pass) {
    for (std::size_t r = 0; r < names.size(); ++r) {
      if (!unknown[r]) continue;
      for (std::size_t v = 0; v < voc.size(); ++v) {
        if (matched_line[v] != 0) continue;
        const bool pair = pass == 0 ? same_normalized(voc[v], names[r].name) : v == r;
        if (!pair) continue;
        rep(names[r].line, "object " + quote(names[r].name) + " is not in the vocabulary; did you mean " +
                               quote(voc[v]) + " (vocabulary line " + std::to_string(voc.line_of(v)) +
                               ")? names must be copied exactly");
        matched_line[v] = names[r].line;
        unknown[r] = 0;
        break;
      }
    }
  }
  for (std::size_t r = 0; r < names.size(); ++r)
    if (unknown[r]) rep(names[r].line, "unexpected object " + quote(names[r].name) + " (not in the vocabulary)");
  for (std::size_t v = 0; v < voc.size(); ++v)
    if (matched_line[v] == 0)
      rep(0, "missing object " + quote(voc[v]) + " (vocabulary line " + std::to_string(voc.line_of(v)) + ")");
  if (rows.data_rows != static_cast<long>(voc.size()))
    rep(0, "answer has " + std::to_string(rows.data_rows) + " objects, the vocabulary has " +
               std::to_string(voc.size()));
}

}  // namespace

Status Vocabulary::parse(const char* text, std::size_t len, PriorReportFn report, void* ctx) {
  Reporter rep{report, ctx, 0};
  names_.clear();
  lines_.clear();
  bool capacity_only = true;
  bool capacity_reported = false;
  long line = 0;
  for (std::size_t start = 0; text && start < len;) {
    std::size_t end = start;
    while (end < len && text[end] != '\n') ++end;
    const std::string t = trim(std::string(text + start, end - start));
    start = end + 1;
    ++line;
    if (t.empty() || t[0] == '#') continue;
    if (t.size() + 1 > cap::kLabelBytes) {
      rep(line, "name " + quote(t) + " is longer than " + std::to_string(cap::kLabelBytes - 1) + " bytes");
      capacity_only = false;
      continue;
    }
    const std::string name(t.c_str());  // up to a zero byte, as a Label keeps it
    std::size_t first = 0;
    while (first < names_.size() && !same_normalized(names_[first], name)) ++first;
    if (first < names_.size()) {
      rep(line, "duplicate name " + quote(name) + " (first on line " + std::to_string(lines_[first]) + ")");
      capacity_only = false;
      continue;
    }
    if (names_.size() >= cap::kMaxPriorClasses) {
      if (!capacity_reported)
        rep(line, "more than " + std::to_string(cap::kMaxPriorClasses) +
                      " names (cap::kMaxPriorClasses); this and all following names dropped");
      capacity_reported = true;
      continue;
    }
    names_.push_back(name);
    lines_.push_back(line);
  }
  if (rep.count == 0) return Status::kOk;
  return capacity_only ? Status::kCapacityExceeded : Status::kParseError;
}

std::size_t Vocabulary::index_of(const std::string& name) const {
  for (std::size_t i = 0; i < names_.size(); ++i)
    if (names_[i] == name) return i;
  return names_.size();
}

Status check_against_vocab(const char* answer, std::size_t len, const char* vocab, std::size_t vlen,
                           PriorReportFn report, void* ctx) {
  Reporter rep{report, ctx, 0};
  AnswerRows rows;
  auto table = std::make_unique<PriorsTable>();  // capacity-sized: not on the stack
  table->parse_csv(answer, len, &forward, &rep, &collect_row, &rows);
  Vocabulary voc;
  voc.parse(vocab, vlen, &forward_vocab, &rep);
  match_rows(rows, voc, rep);
  return rep.count == 0 ? Status::kOk : Status::kParseError;
}

std::size_t build_prompt(const char* vocab_text, std::size_t len, char* out, std::size_t out_cap) {
  if (!out || out_cap == 0) return 0;
  out[0] = 0;
  Vocabulary voc;
  if (voc.parse(vocab_text, len, nullptr, nullptr) != Status::kOk || voc.size() == 0) return 0;
  std::string prompt = std::string(kPriorsPrompt) + "\n\n";
  for (std::size_t i = 0; i < voc.size(); ++i) prompt += voc[i] + "\n";
  if (prompt.size() + 1 > out_cap) return 0;
  std::memcpy(out, prompt.c_str(), prompt.size() + 1);
  return prompt.size();
}

}  // namespace objslam::sim
