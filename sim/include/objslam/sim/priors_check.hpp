#pragma once
// The offline side of the LLM priors (paper §III-D): the paper's prompt, the
// vocabulary (one object name per line) and the check of a model's answer - a
// priors table - against the vocabulary it was asked about. `objslam priors
// prompt|check|generate` and the generator (llm.hpp) use them; the robot does
// not (it reads tables with core's PriorsTable, objslam/core/frontend/priors.hpp,
// whose parser this check runs first). Problems go to a PriorReportFn with
// their 1-based line, as core's parser reports them.
#include <cstddef>
#include <string>
#include <vector>

#include "objslam/core/frontend/priors.hpp"
#include "objslam/core/status.hpp"

namespace objslam::sim {

/// The paper's prompt, verbatim. build_prompt() appends the object list.
inline constexpr const char kPriorsPrompt[] =
    "Provide commonsense knowledge about the physical dimensions and orientation of the following objects. "
    "Generate a CSV with columns (object, length, width, height, orientation) where dimensions are in meters, "
    "orientation is coded as 0=vertical, 1=horizontal, 2=uncertain. Preserve the exact object names from the "
    "input list and maintain the same number of objects.";

/// A list of names, one per line ('#' comments and blank lines ignored, names
/// trimmed): the vocabulary files core/data/vocab_*.txt and a detector's
/// class list. At most cap::kMaxPriorClasses names (what a table the core
/// reads can hold), each shorter than cap::kLabelBytes.
class Vocabulary {
 public:
  /// Reports duplicates (after normalize_label), over-long names and capacity.
  Status parse(const char* text, std::size_t len, PriorReportFn report, void* ctx);
  std::size_t size() const { return names_.size(); }
  const std::string& operator[](std::size_t i) const { return names_[i]; }
  long line_of(std::size_t i) const { return lines_[i]; }
  /// Index of the exact name, or size() when absent.
  std::size_t index_of(const std::string& name) const;

 private:
  std::vector<std::string> names_;
  std::vector<long> lines_;
};

/// Validates an answer (a priors CSV) against a vocabulary (one name per
/// line): every table problem of PriorsTable::parse_csv(), plus the same count
/// and the exact names: missing (line 0, message names the vocabulary line),
/// extra, renamed (an unknown row that normalises to a missing name, or sits
/// at the position of a missing name: "did you mean"), duplicated. The ORDER
/// of rows may differ from the vocabulary's (rows are matched by name).
/// Vocabulary problems are reported at line 0 prefixed "vocabulary line N:".
Status check_against_vocab(const char* answer, std::size_t len, const char* vocab, std::size_t vlen,
                           PriorReportFn report, void* ctx);

/// The prompt for a vocabulary: kPriorsPrompt, then "\n\n", then each name
/// of vocab_text (parsed as a Vocabulary: trimmed, comments and blank lines
/// dropped) followed by "\n". Writes a zero-terminated string to out and
/// returns its length (without the zero); 0 if it does not fit in out_cap
/// (or the vocabulary is empty or broken).
std::size_t build_prompt(const char* vocab_text, std::size_t len, char* out, std::size_t out_cap);

}  // namespace objslam::sim
