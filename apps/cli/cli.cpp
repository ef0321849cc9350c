// The shared command-line parser (objslam/apps/cli.hpp).
#include "objslam/apps/cli.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>

namespace objslam::cli {

Parser& Parser::flag(const std::string& name, bool* dst, bool value) {
  return flag(name, [dst, value] { *dst = value; });
}

Parser& Parser::flag(const std::string& name, std::function<void()> fn) {
  Option o;
  o.name = name;
  o.on_flag = std::move(fn);
  options_.push_back(std::move(o));
  return *this;
}

Parser& Parser::text(const std::string& name, std::string* dst) {
  return value(name, [dst](const std::string& v, std::string*) {
    *dst = v;
    return true;
  });
}

Parser& Parser::value(const std::string& name, ValueFn fn) {
  Option o;
  o.name = name;
  o.takes_value = true;
  o.on_value = std::move(fn);
  options_.push_back(std::move(o));
  return *this;
}

Parser& Parser::positionals(std::vector<std::string>* dst) {
  positionals_ = dst;
  return *this;
}

const Parser::Option* Parser::find(const std::string& name) const {
  for (const Option& o : options_)
    if (o.name == name) return &o;
  return nullptr;
}

Parser::Result Parser::parse(int argc, char* const* argv, int first) {
  error_.clear();
  for (int i = first; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-h" || a == "--help") return Result::kHelp;
    const Option* o = find(a);
    if (!o) {
      if (a.size() > 1 && a[0] == '-') {
        error_ = "unknown option '" + a + "'";
        return Result::kError;
      }
      if (!positionals_) {
        error_ = "unexpected argument '" + a + "'";
        return Result::kError;
      }
      positionals_->push_back(a);
      continue;
    }
    if (!o->takes_value) {
      o->on_flag();
      continue;
    }
    if (i + 1 >= argc) {
      error_ = a + " needs a value";
      return Result::kError;
    }
    std::string why;
    if (!o->on_value(argv[++i], &why)) {
      error_ = a + " " + (why.empty() ? "has a bad value '" + std::string(argv[i]) + "'" : why);
      return Result::kError;
    }
  }
  return Result::kOk;
}

int Parser::parse_command(int argc, char* const* argv, const std::function<void()>& help, int first) {
  switch (parse(argc, argv, first)) {
    case Result::kOk: return -1;
    case Result::kHelp: help(); return 0;
    case Result::kError: break;
  }
  print_error(stderr);
  return 2;
}

void Parser::print_error(std::FILE* f) const { std::fprintf(f, "%s: %s\n", program_.c_str(), error_.c_str()); }

bool parse_real(const std::string& s, double* v) {
  char* end = nullptr;
  const double x = std::strtod(s.c_str(), &end);
  if (s.empty() || *end || !std::isfinite(x)) return false;
  *v = x;
  return true;
}

bool parse_long(const std::string& s, long* v) {
  char* end = nullptr;
  errno = 0;
  const long x = std::strtol(s.c_str(), &end, 10);
  if (s.empty() || *end || errno == ERANGE) return false;
  *v = x;
  return true;
}

bool parse_u64(const std::string& s, std::uint64_t* v) {
  if (s.empty() || s[0] < '0' || s[0] > '9') return false;
  char* end = nullptr;
  errno = 0;
  const unsigned long long x = std::strtoull(s.c_str(), &end, 10);
  if (*end || errno == ERANGE) return false;
  *v = x;
  return true;
}

namespace {
template <class Int>
ValueFn integer_in(Int* dst, long lo, long hi, std::string why) {
  return [=](const std::string& v, std::string* w) {
    long n = 0;
    if (!parse_long(v, &n) || n < lo || n > hi) return *w = why, false;
    *dst = static_cast<Int>(n);
    return true;
  };
}
}  // namespace

ValueFn integer(int* dst, long lo, long hi, std::string why) { return integer_in(dst, lo, hi, std::move(why)); }
ValueFn integer(long* dst, long lo, long hi, std::string why) { return integer_in(dst, lo, hi, std::move(why)); }

ValueFn real(double* dst, std::function<bool(double)> ok, std::string why) {
  return [=](const std::string& v, std::string* w) {
    double x = 0;
    if (!parse_real(v, &x) || !ok(x)) return *w = why, false;
    *dst = x;
    return true;
  };
}

}  // namespace objslam::cli
