#pragma once
// Text-file helpers shared by every dataset reader (no OpenCV): reading a
// file into numbered lines, splitting CSV and whitespace-separated fields,
// strict number parsing, exact decimal timestamps, and a header-checked CSV
// table. Every reader parses from memory (parse_*) so that the fuzzers in
// sim/fuzz/ drive the same code as the file readers (read_*).
#include <cstdint>
#include <string>
#include <vector>

#include "objslam/io/diag.hpp"

namespace objslam::io {

struct TextLine {
  long number = 0;   ///< 1-based line number in the file
  std::string text;  ///< without the line terminator ("\n", "\r\n")
};

/// Reads a whole file. False (and an error "path: cannot open ...") when the
/// file cannot be read; when `required` is false a missing file is not an
/// error (the caller checks path_exists first if it wants to know).
bool read_text_file(const std::string& path, std::string& out, Diagnostics& diag, bool required = true);
/// Splits text into numbered lines (CR before LF removed).
std::vector<TextLine> split_lines(const std::string& text);

bool path_exists(const std::string& path);
bool is_directory(const std::string& path);
/// "dir/name" (name returned unchanged when it is absolute or dir is empty).
std::string join_path(const std::string& dir, const std::string& name);
/// Last path component without its final extension ("a/b/1.5.txt" -> "1.5").
std::string path_stem(const std::string& path);
/// Last path component ("a/b/c.txt" -> "c.txt"; trailing '/' ignored).
std::string path_filename(const std::string& path);
/// Sorted regular-file names (not paths) in dir ending in `suffix`.
std::vector<std::string> list_files(const std::string& dir, const std::string& suffix);

std::string trim(const std::string& s);
/// True for empty lines, lines of blanks and lines whose first non-blank is '#'.
bool is_blank_or_comment(const std::string& line);
/// Splits a TUM-style line on blanks, tabs and commas (as associate.py does).
std::vector<std::string> split_ws(const std::string& line);
/// Splits one CSV record on commas; fields are trimmed; a field may be
/// double-quoted ("a,b" and "" for a quote inside). `ok` is false on an
/// unterminated quote.
std::vector<std::string> split_csv(const std::string& line, bool* ok = nullptr);
/// Quotes a CSV field when it contains a comma, quote or leading/trailing blank.
std::string csv_quote(const std::string& field);

/// Whole-string decimal number ("1.5", "-2e3", "+4"); false for empty, junk,
/// trailing characters, NaN and Inf (locale-independent).
bool parse_double(const std::string& s, double& v);
/// Whole-string integer within [-2^31, 2^31).
bool parse_int(const std::string& s, int& v);
/// Exact decimal seconds -> int64 nanoseconds ("1341841278.8427" ->
/// 1341841278842700000), rounding beyond 9 fraction digits half-up; accepts an
/// exponent by falling back to double. False for junk, negative or > ~292 years.
bool parse_timestamp_ns(const std::string& s, std::int64_t& t_ns);
/// Seconds with 6 decimals from nanoseconds, exact (integer arithmetic,
/// rounded half away from zero): 1341841278842700000 -> "1341841278.842700".
std::string format_timestamp(std::int64_t t_ns);
/// The current UTC wall-clock time through strftime(`format`), e.g.
/// "%Y-%m-%dT%H:%M:%SZ": the date line of reports and generated files.
std::string utc_now(const char* format);

/// A CSV file with a header line. Columns are found by name, so their order
/// is free; `required` columns must all be present, `optional` may be, and any
/// other column is reported once as a warning and ignored. Blank lines and
/// '#' comment lines (before or after the header) are skipped.
class CsvTable {
 public:
  struct Row {
    long line = 0;
    std::vector<std::string> fields;  ///< indexed like the header
  };
  /// False (error at the header line) when the header lacks a required column
  /// or the text has no header. Rows with the wrong number of fields are
  /// reported ("expected N fields, got M") and left out of rows().
  bool parse(const std::string& text, const std::string& file, const std::vector<std::string>& required,
             const std::vector<std::string>& optional, Diagnostics& diag);
  /// Column index of `name`, -1 when absent.
  int column(const std::string& name) const;
  const std::vector<Row>& rows() const { return rows_; }
  const std::vector<std::string>& header() const { return header_; }
  long header_line() const { return header_line_; }

 private:
  std::vector<std::string> header_;
  std::vector<Row> rows_;
  long header_line_ = 0;
};

/// Helper for row readers: parses field `col` of `row` as a finite double,
/// reporting "file:line: column 'name': 'text' is not a finite number" as a
/// warning (the caller skips the row).
bool csv_double(const CsvTable& t, const CsvTable::Row& row, const std::string& col, const std::string& file,
                Diagnostics& diag, double& v);
bool csv_int(const CsvTable& t, const CsvTable::Row& row, const std::string& col, const std::string& file,
             Diagnostics& diag, int& v);

}  // namespace objslam::io
