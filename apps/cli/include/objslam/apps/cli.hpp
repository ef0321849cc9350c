#pragma once
// The one command-line parser of the programs in apps/ (objslam and its
// commands, objslam-live, objslam-vo-eval). A command declares its options,
// then parses:
//
//   cli::Parser p("objslam eval");
//   p.text("--run", &cmd.run_dir).flag("--strict", &cmd.strict)
//    .value("--gate", [&](const std::string& v, std::string* why) { ... });
//   switch (p.parse(argc, argv)) { case kHelp: usage(stdout); return 0; case kError: ... }
//
// Options are "--name" (a flag) or "--name VALUE" (the next argument, even
// when it starts with '-'); -h and --help stop the parse (kHelp). Anything
// else that starts with '-' is an unknown option; other arguments are
// positional, and an error unless positionals() was given. Errors are one
// line without the program's name: "--every must be a positive integer",
// "--out needs a value", "unknown option '--x'". Nothing here prints or exits.
// Standard C++ only (also cross-built with the OpenCV-free commands).
#include <cstdint>
#include <cstdio>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace objslam::cli {

/// Reads one option's value; false with *why set to what the value must be
/// ("must be a positive integer"), which the error prefixes with the option name.
using ValueFn = std::function<bool(const std::string& value, std::string* why)>;

class Parser {
 public:
  enum class Result { kOk, kHelp, kError };

  explicit Parser(std::string program) : program_(std::move(program)) {}

  /// --name: *dst = value.
  Parser& flag(const std::string& name, bool* dst, bool value = true);
  /// --name: calls fn.
  Parser& flag(const std::string& name, std::function<void()> fn);
  /// --name VALUE: *dst = VALUE.
  Parser& text(const std::string& name, std::string* dst);
  /// --name VALUE, read by fn.
  Parser& value(const std::string& name, ValueFn fn);
  /// --name WORD, one of `words` ("NAME must be a|b|c" otherwise).
  template <class E>
  Parser& choice(const std::string& name, E* dst, std::vector<std::pair<std::string, E>> words);
  /// Where the positional arguments go, in order (without it they are errors).
  Parser& positionals(std::vector<std::string>* dst);

  /// Parses argv[first..argc). Options may repeat; each is applied in order.
  Result parse(int argc, char* const* argv, int first = 1);
  /// parse() for a command: -1 to go on, else its exit code: 0 after --help
  /// (help() prints the usage), 2 after an error (print_error(stderr)).
  int parse_command(int argc, char* const* argv, const std::function<void()>& help, int first = 1);
  /// The last parse's error (empty after kOk and kHelp).
  const std::string& error() const { return error_; }
  const std::string& program() const { return program_; }
  /// "PROGRAM: ERROR" on f (after kError).
  void print_error(std::FILE* f) const;

 private:
  struct Option {
    std::string name;
    bool takes_value = false;
    std::function<void()> on_flag;
    ValueFn on_value;
  };
  const Option* find(const std::string& name) const;

  std::string program_;
  std::vector<Option> options_;
  std::vector<std::string>* positionals_ = nullptr;
  std::string error_;
};

template <class E>
Parser& Parser::choice(const std::string& name, E* dst, std::vector<std::pair<std::string, E>> words) {
  return value(name, [dst, words = std::move(words)](const std::string& v, std::string* why) {
    std::string all;
    for (const auto& [word, e] : words) {
      if (v == word) {
        *dst = e;
        return true;
      }
      all += (all.empty() ? "" : "|") + word;
    }
    *why = "must be " + all;
    return false;
  });
}

// Value readers for value(): the whole text must be the number.
/// A finite floating-point number.
bool parse_real(const std::string& s, double* v);
/// A decimal integer (optional sign).
bool parse_long(const std::string& s, long* v);
/// A non-negative decimal integer (no sign).
bool parse_u64(const std::string& s, std::uint64_t* v);

// Ready-made readers for value(); `why` completes the error "NAME why".
/// A whole number in [lo, hi] into *dst.
ValueFn integer(int* dst, long lo, long hi, std::string why);
ValueFn integer(long* dst, long lo, long hi, std::string why);
/// A finite number for which ok(x) holds into *dst.
ValueFn real(double* dst, std::function<bool(double)> ok, std::string why);

}  // namespace objslam::cli
