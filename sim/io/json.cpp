// A small JSON parser with line numbers (see importers.hpp, JsonValue).
#include <cstdint>

#include "objslam/io/csv.hpp"
#include "objslam/sim/importers.hpp"
#include "objslam/sim/io_names.hpp"

namespace objslam::sim {

const JsonValue* JsonValue::get(const std::string& key) const {
  if (type != Type::kObject) return nullptr;
  for (const auto& kv : object) {
    if (kv.first == key) return &kv.second;
  }
  return nullptr;
}

namespace {

class Parser {
 public:
  explicit Parser(const std::string& t) : s_(t) {}

  bool document(JsonValue& out, std::string& err) {
    skip();
    if (!value(out, 0)) {
      err = "line " + std::to_string(line_) + ": " + err_;
      return false;
    }
    skip();
    if (i_ != s_.size()) {
      err = "line " + std::to_string(line_) + ": unexpected characters after the JSON value";
      return false;
    }
    return true;
  }

 private:
  static constexpr int kMaxDepth = 200;
  const std::string& s_;
  std::size_t i_ = 0;
  long line_ = 1;
  std::string err_;

  bool fail(const std::string& m) {
    err_ = m;
    return false;
  }
  void skip() {
    while (i_ < s_.size()) {
      const char c = s_[i_];
      if (c == '\n') {
        ++line_;
      } else if (c != ' ' && c != '\t' && c != '\r') {
        break;
      }
      ++i_;
    }
  }
  bool literal(const char* w) {
    std::size_t k = 0;
    for (; w[k]; ++k) {
      if (i_ + k >= s_.size() || s_[i_ + k] != w[k]) return false;
    }
    i_ += k;
    return true;
  }
  static void utf8(std::uint32_t cp, std::string& o) {
    if (cp < 0x80) {
      o.push_back(static_cast<char>(cp));
    } else if (cp < 0x800) {
      o.push_back(static_cast<char>(0xC0 | (cp >> 6)));
      o.push_back(static_cast<char>(0x80 | (cp & 0x3F)));
    } else if (cp < 0x10000) {
      o.push_back(static_cast<char>(0xE0 | (cp >> 12)));
      o.push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F)));
      o.push_back(static_cast<char>(0x80 | (cp & 0x3F)));
    } else {
      o.push_back(static_cast<char>(0xF0 | (cp >> 18)));
      o.push_back(static_cast<char>(0x80 | ((cp >> 12) & 0x3F)));
      o.push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F)));
      o.push_back(static_cast<char>(0x80 | (cp & 0x3F)));
    }
  }
  bool hex4(std::uint32_t& v) {
    if (i_ + 4 > s_.size()) return false;
    v = 0;
    for (int k = 0; k < 4; ++k) {
      const char c = s_[i_++];
      v <<= 4;
      if (c >= '0' && c <= '9') v |= static_cast<std::uint32_t>(c - '0');
      else if (c >= 'a' && c <= 'f') v |= static_cast<std::uint32_t>(c - 'a' + 10);
      else if (c >= 'A' && c <= 'F') v |= static_cast<std::uint32_t>(c - 'A' + 10);
      else return false;
    }
    return true;
  }
  bool string(std::string& o) {
    ++i_;  // opening quote
    o.clear();
    while (true) {
      if (i_ >= s_.size()) return fail("unterminated string");
      const char c = s_[i_++];
      if (c == '"') return true;
      if (static_cast<unsigned char>(c) < 0x20) return fail("control character in string");
      if (c != '\\') {
        o.push_back(c);
        continue;
      }
      if (i_ >= s_.size()) return fail("unterminated string");
      const char e = s_[i_++];
      switch (e) {
        case '"': o.push_back('"'); break;
        case '\\': o.push_back('\\'); break;
        case '/': o.push_back('/'); break;
        case 'b': o.push_back('\b'); break;
        case 'f': o.push_back('\f'); break;
        case 'n': o.push_back('\n'); break;
        case 'r': o.push_back('\r'); break;
        case 't': o.push_back('\t'); break;
        case 'u': {
          std::uint32_t cp;
          if (!hex4(cp)) return fail("bad \\u escape");
          if (cp >= 0xD800 && cp < 0xDC00) {
            std::uint32_t lo;
            if (i_ + 2 > s_.size() || s_[i_] != '\\' || s_[i_ + 1] != 'u') return fail("unpaired surrogate");
            i_ += 2;
            if (!hex4(lo) || lo < 0xDC00 || lo >= 0xE000) return fail("unpaired surrogate");
            cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
          } else if (cp >= 0xDC00 && cp < 0xE000) {
            return fail("unpaired surrogate");
          }
          utf8(cp, o);
          break;
        }
        default: return fail("bad escape in string");
      }
    }
  }
  bool value(JsonValue& v, int depth) {
    if (depth > kMaxDepth) return fail("nesting deeper than 200 levels");
    skip();
    v.line = line_;
    if (i_ >= s_.size()) return fail("unexpected end of input");
    const char c = s_[i_];
    if (c == '{') {
      v.type = JsonValue::Type::kObject;
      ++i_;
      skip();
      if (i_ < s_.size() && s_[i_] == '}') {
        ++i_;
        return true;
      }
      while (true) {
        skip();
        if (i_ >= s_.size() || s_[i_] != '"') return fail("expected a string key");
        std::string key;
        if (!string(key)) return false;
        skip();
        if (i_ >= s_.size() || s_[i_] != ':') return fail("expected ':'");
        ++i_;
        v.object.emplace_back(std::move(key), JsonValue{});
        if (!value(v.object.back().second, depth + 1)) return false;
        skip();
        if (i_ < s_.size() && s_[i_] == ',') {
          ++i_;
          continue;
        }
        if (i_ < s_.size() && s_[i_] == '}') {
          ++i_;
          return true;
        }
        return fail("expected ',' or '}'");
      }
    }
    if (c == '[') {
      v.type = JsonValue::Type::kArray;
      ++i_;
      skip();
      if (i_ < s_.size() && s_[i_] == ']') {
        ++i_;
        return true;
      }
      while (true) {
        v.array.emplace_back();
        if (!value(v.array.back(), depth + 1)) return false;
        skip();
        if (i_ < s_.size() && s_[i_] == ',') {
          ++i_;
          continue;
        }
        if (i_ < s_.size() && s_[i_] == ']') {
          ++i_;
          return true;
        }
        return fail("expected ',' or ']'");
      }
    }
    if (c == '"') {
      v.type = JsonValue::Type::kString;
      return string(v.string);
    }
    if (literal("true")) {
      v.type = JsonValue::Type::kBool;
      v.b = true;
      return true;
    }
    if (literal("false")) {
      v.type = JsonValue::Type::kBool;
      return true;
    }
    if (literal("null")) return true;
    if (c == '-' || (c >= '0' && c <= '9')) {
      const std::size_t b = i_;
      while (i_ < s_.size()) {
        const char d = s_[i_];
        if ((d >= '0' && d <= '9') || d == '-' || d == '+' || d == '.' || d == 'e' || d == 'E') {
          ++i_;
        } else {
          break;
        }
      }
      v.type = JsonValue::Type::kNumber;
      if (!parse_double(s_.substr(b, i_ - b), v.number)) return fail("malformed or non-finite number");
      return true;
    }
    return fail(std::string("unexpected character '") + c + "'");
  }
};

}  // namespace

bool parse_json(const std::string& text, JsonValue& out, std::string& err) {
  out = JsonValue{};
  Parser p(text);
  return p.document(out, err);
}

}  // namespace objslam::sim
