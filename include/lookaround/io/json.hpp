// JsonValue and parse_json: a small JSON reader (standard library only) for the files the
// library writes itself, such as a run's trajectories.json; errors name the byte offset.
#pragma once

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace lookaround {

/// One JSON value; an object keeps its members in file order, names in `keys` and values in
/// `values` (parallel lists: a list of pairs of this still incomplete type does not compile
/// with every standard library).
struct JsonValue {
  enum class Kind { null, boolean, number, string, array, object };
  Kind kind = Kind::null;
  bool boolean = false;
  double number = 0;
  std::string string;
  std::vector<JsonValue> array;
  std::vector<std::string> keys;
  std::vector<JsonValue> values;
  /// Where the value was written: bytes [begin, end) of the parsed text (so a reader can compare
  /// values as written, as run.json's resume check does).
  std::size_t begin = 0, end = 0;

  /// The member `key`, or nullptr (also when this is not an object).
  const JsonValue* find(const std::string& key) const {
    for (std::size_t k = 0; k < keys.size(); ++k)
      if (keys[k] == key) return &values[k];
    return nullptr;
  }
};

namespace detail {
class JsonParser {
 public:
  JsonParser(std::string_view text, std::string what) : s_(text), what_(std::move(what)) {}
  JsonValue document() {
    JsonValue v = value(0);
    skip();
    if (p_ != s_.size()) fail("text after the value");
    return v;
  }

 private:
  static constexpr int max_depth = 200;  // deeper nesting is refused, not a stack overflow
  std::string_view s_;
  std::string what_;
  std::size_t p_ = 0;

  [[noreturn]] void fail(const std::string& why) const {
    throw std::runtime_error(what_ + ": malformed JSON at byte " + std::to_string(p_) + ": " + why);
  }
  void skip() {
    while (p_ < s_.size() && (s_[p_] == ' ' || s_[p_] == '\n' || s_[p_] == '\r' || s_[p_] == '\t'))
      ++p_;
  }
  bool literal(std::string_view word) {
    if (s_.substr(p_, word.size()) != word) return false;
    p_ += word.size();
    return true;
  }
  JsonValue value(int depth) {
    if (depth > max_depth) fail("nested deeper than " + std::to_string(max_depth));
    skip();
    const std::size_t begin = p_;
    JsonValue v = parse_value(depth);
    v.begin = begin;
    v.end = p_;
    return v;
  }
  JsonValue parse_value(int depth) {
    if (p_ >= s_.size()) fail("unexpected end of text");
    JsonValue v;
    const char c = s_[p_];
    if (c == '{') {
      v.kind = JsonValue::Kind::object;
      ++p_;
      skip();
      if (p_ < s_.size() && s_[p_] == '}') {
        ++p_;
        return v;
      }
      for (;;) {
        skip();
        if (p_ >= s_.size() || s_[p_] != '"') fail("expected a member name");
        std::string key = string();
        skip();
        if (p_ >= s_.size() || s_[p_] != ':') fail("expected ':'");
        ++p_;
        JsonValue member = value(depth + 1);
        v.keys.push_back(std::move(key));
        v.values.push_back(std::move(member));
        skip();
        if (p_ < s_.size() && s_[p_] == ',') {
          ++p_;
          continue;
        }
        if (p_ < s_.size() && s_[p_] == '}') {
          ++p_;
          return v;
        }
        fail("expected ',' or '}'");
      }
    }
    if (c == '[') {
      v.kind = JsonValue::Kind::array;
      ++p_;
      skip();
      if (p_ < s_.size() && s_[p_] == ']') {
        ++p_;
        return v;
      }
      for (;;) {
        v.array.push_back(value(depth + 1));
        skip();
        if (p_ < s_.size() && s_[p_] == ',') {
          ++p_;
          continue;
        }
        if (p_ < s_.size() && s_[p_] == ']') {
          ++p_;
          return v;
        }
        fail("expected ',' or ']'");
      }
    }
    if (c == '"') {
      v.kind = JsonValue::Kind::string;
      v.string = string();
      return v;
    }
    if (literal("true") || literal("false")) {
      v.kind = JsonValue::Kind::boolean;
      v.boolean = s_[p_ - 4] == 't';  // "true" ends here; "false" has 'a' there
      return v;
    }
    if (literal("null")) return v;
    if (c == '-' || (c >= '0' && c <= '9')) {
      v.kind = JsonValue::Kind::number;
      v.number = number();
      return v;
    }
    fail(std::string("unexpected character '") + c + "'");
  }
  double number() {
    const std::size_t start = p_;
    const auto digits = [&] {
      const std::size_t d = p_;
      while (p_ < s_.size() && s_[p_] >= '0' && s_[p_] <= '9') ++p_;
      if (p_ == d) fail("a number needs digits");
    };
    if (s_[p_] == '-') ++p_;
    digits();
    if (p_ < s_.size() && s_[p_] == '.') ++p_, digits();
    if (p_ < s_.size() && (s_[p_] == 'e' || s_[p_] == 'E')) {
      ++p_;
      if (p_ < s_.size() && (s_[p_] == '+' || s_[p_] == '-')) ++p_;
      digits();
    }
    const std::string token(s_.substr(start, p_ - start));
    errno = 0;
    const double x = std::strtod(token.c_str(), nullptr);
    if (errno == ERANGE && !std::isfinite(x)) fail("number " + token + " out of range");
    return x;
  }
  unsigned hex4() {
    if (p_ + 4 > s_.size()) fail("a \\u escape needs four hex digits");
    unsigned u = 0;
    for (int k = 0; k < 4; ++k) {
      const char h = s_[p_++];
      u <<= 4;
      if (h >= '0' && h <= '9')
        u |= static_cast<unsigned>(h - '0');
      else if (h >= 'a' && h <= 'f')
        u |= static_cast<unsigned>(h - 'a' + 10);
      else if (h >= 'A' && h <= 'F')
        u |= static_cast<unsigned>(h - 'A' + 10);
      else
        fail("a \\u escape needs four hex digits");
    }
    return u;
  }
  std::string string() {
    ++p_;  // the opening quote
    std::string out;
    for (;;) {
      if (p_ >= s_.size()) fail("unterminated string");
      const char c = s_[p_++];
      if (c == '"') return out;
      if (static_cast<unsigned char>(c) < 0x20) fail("a control character in a string");
      if (c != '\\') {
        out += c;
        continue;
      }
      if (p_ >= s_.size()) fail("unterminated string");
      const char e = s_[p_++];
      switch (e) {
        case '"':
        case '\\':
        case '/':
          out += e;
          break;
        case 'b':
          out += '\b';
          break;
        case 'f':
          out += '\f';
          break;
        case 'n':
          out += '\n';
          break;
        case 'r':
          out += '\r';
          break;
        case 't':
          out += '\t';
          break;
        case 'u': {
          unsigned u = hex4();
          if (u >= 0xD800 && u < 0xDC00 && literal("\\u")) {  // a surrogate pair
            const unsigned low = hex4();
            if (low < 0xDC00 || low >= 0xE000) fail("an unpaired surrogate");
            u = 0x10000 + ((u - 0xD800) << 10) + (low - 0xDC00);
          }
          if (u < 0x80) {
            out += static_cast<char>(u);
          } else if (u < 0x800) {
            out += static_cast<char>(0xC0 | (u >> 6));
            out += static_cast<char>(0x80 | (u & 0x3F));
          } else if (u < 0x10000) {
            out += static_cast<char>(0xE0 | (u >> 12));
            out += static_cast<char>(0x80 | ((u >> 6) & 0x3F));
            out += static_cast<char>(0x80 | (u & 0x3F));
          } else {
            out += static_cast<char>(0xF0 | (u >> 18));
            out += static_cast<char>(0x80 | ((u >> 12) & 0x3F));
            out += static_cast<char>(0x80 | ((u >> 6) & 0x3F));
            out += static_cast<char>(0x80 | (u & 0x3F));
          }
          break;
        }
        default:
          fail(std::string("unknown escape \\") + e);
      }
    }
  }
};
}  // namespace detail

/// Parses `text` as one JSON value; throws std::runtime_error naming `what` (e.g. the file) and
/// the byte where it is malformed.
inline JsonValue parse_json(std::string_view text, const std::string& what = "JSON") {
  return detail::JsonParser(text, what).document();
}

}  // namespace lookaround
