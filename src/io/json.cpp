#include "json.hpp"

#include "errors.hpp"
#include "text.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>

namespace frethand::io {

const JsonValue* JsonValue::find(std::string_view key) const {
  if (kind != Kind::object) return nullptr;
  for (const auto& [k, v] : members)
    if (k == key) return &v;
  return nullptr;
}

namespace {

class JsonParser {
public:
  JsonParser(const std::string& path, std::string_view s) : path_(path), s_(s) {}

  JsonValue document() {
    JsonValue v = value(0);
    space();
    if (pos_ != s_.size()) fail("unexpected text after the JSON value");
    return v;
  }

private:
  [[noreturn]] void fail(const std::string& msg) const {
    const LineCol at = line_col(s_, pos_);
    fail_at_line(path_, at.line, at.column, msg);
  }
  void space() {
    while (pos_ < s_.size() &&
           (s_[pos_] == ' ' || s_[pos_] == '\t' || s_[pos_] == '\n' || s_[pos_] == '\r'))
      ++pos_;
  }
  // After a member or an item: true past a ',' (another follows), false past `close`.
  bool more(char close, const char* expected) {
    space();
    if (pos_ < s_.size() && (s_[pos_] == ',' || s_[pos_] == close)) return s_[pos_++] == ',';
    fail(pos_ >= s_.size() ? "unexpected end of JSON" : expected);
  }
  bool literal(std::string_view word) {
    if (s_.substr(pos_, word.size()) != word) return false;
    pos_ += word.size();
    return true;
  }

  JsonValue value(int depth) {
    if (depth > kMaxJsonDepth) fail("JSON nested too deeply");
    space();
    if (pos_ >= s_.size()) fail("unexpected end of JSON");
    JsonValue v;
    v.offset = pos_;
    const char c = s_[pos_];
    if (c == '{') {
      v.kind = JsonValue::Kind::object;
      ++pos_;
      space();
      if (pos_ < s_.size() && s_[pos_] == '}') return ++pos_, v;
      while (true) {
        space();
        if (pos_ >= s_.size() || s_[pos_] != '"') fail("expected a member name in quotes");
        std::string key = string();
        space();
        if (pos_ >= s_.size() || s_[pos_] != ':') fail("expected ':' after a member name");
        ++pos_;
        v.members.emplace_back(std::move(key), value(depth + 1));
        if (!more('}', "expected ',' or '}' in an object")) return v;
      }
    }
    if (c == '[') {
      v.kind = JsonValue::Kind::array;
      ++pos_;
      space();
      if (pos_ < s_.size() && s_[pos_] == ']') return ++pos_, v;
      while (true) {
        v.items.push_back(value(depth + 1));
        if (!more(']', "expected ',' or ']' in an array")) return v;
      }
    }
    if (c == '"') {
      v.kind = JsonValue::Kind::string;
      v.string = string();
      return v;
    }
    if (literal("true")) {
      v.kind = JsonValue::Kind::boolean;
      v.boolean = true;
      return v;
    }
    if (literal("false")) {
      v.kind = JsonValue::Kind::boolean;
      return v;
    }
    if (literal("null")) return v;
    if (c == '-' || (c >= '0' && c <= '9')) {
      v.kind = JsonValue::Kind::number;
      v.number = number();
      return v;
    }
    fail(std::string("unexpected '") + c + "' in JSON");
  }

  // -?(0|[1-9][0-9]*)(\.[0-9]+)?([eE][+-]?[0-9]+)? per RFC 8259 §6.
  double number() {
    const std::size_t start = pos_;
    auto digits = [&] {
      const std::size_t from = pos_;
      while (pos_ < s_.size() && s_[pos_] >= '0' && s_[pos_] <= '9') ++pos_;
      return pos_ > from;
    };
    if (s_[pos_] == '-') ++pos_;
    if (pos_ < s_.size() && s_[pos_] == '0')
      ++pos_;
    else if (!digits())
      fail("bad number");
    if (pos_ < s_.size() && s_[pos_] == '.') {
      ++pos_;
      if (!digits()) fail("bad number: digits expected after '.'");
    }
    if (pos_ < s_.size() && (s_[pos_] == 'e' || s_[pos_] == 'E')) {
      ++pos_;
      if (pos_ < s_.size() && (s_[pos_] == '+' || s_[pos_] == '-')) ++pos_;
      if (!digits()) fail("bad number: exponent digits expected");
    }
    double out = 0;
#if defined(__cpp_lib_to_chars)
    const bool read = std::from_chars(s_.data() + start, s_.data() + pos_, out).ec == std::errc();
#else
    // libc++ before 17 (emscripten's) has no floating-point from_chars. The text is a checked
    // JSON number, which strtod reads alike in the "C" locale, the only one WebAssembly has.
    const std::string text(s_.substr(start, pos_ - start));
    errno = 0;
    out = std::strtod(text.c_str(), nullptr);
    const bool read = errno != ERANGE;
#endif
    if (!read || !std::isfinite(out)) {
      pos_ = start;
      fail("number out of range");
    }
    return out;
  }

  std::string string() {
    ++pos_; // opening quote
    std::string out;
    while (true) {
      if (pos_ >= s_.size()) fail("unterminated string");
      const char c = s_[pos_++];
      if (c == '"') return out;
      if (static_cast<unsigned char>(c) < 0x20) {
        --pos_;
        fail("control character in a string");
      }
      if (c != '\\') {
        out += c;
        continue;
      }
      if (pos_ >= s_.size()) fail("unterminated string");
      const char e = s_[pos_++];
      switch (e) {
      case '"': out += '"'; break;
      case '\\': out += '\\'; break;
      case '/': out += '/'; break;
      case 'b': out += '\b'; break;
      case 'f': out += '\f'; break;
      case 'n': out += '\n'; break;
      case 'r': out += '\r'; break;
      case 't': out += '\t'; break;
      case 'u': append_utf8(out, code_point()); break;
      default: --pos_; fail("bad escape in a string");
      }
    }
  }
  unsigned hex4() {
    if (pos_ + 4 > s_.size()) fail("bad \\u escape");
    unsigned v = 0;
    for (int i = 0; i < 4; ++i) {
      const char h = s_[pos_++];
      v <<= 4;
      if (h >= '0' && h <= '9')
        v |= static_cast<unsigned>(h - '0');
      else if (h >= 'a' && h <= 'f')
        v |= static_cast<unsigned>(h - 'a' + 10);
      else if (h >= 'A' && h <= 'F')
        v |= static_cast<unsigned>(h - 'A' + 10);
      else
        fail("bad \\u escape");
    }
    return v;
  }
  // A \u escape, joining a UTF-16 surrogate pair; a lone surrogate becomes U+FFFD.
  unsigned code_point() {
    const unsigned hi = hex4();
    if (hi < 0xD800 || hi > 0xDFFF) return hi;
    if (hi <= 0xDBFF && s_.substr(pos_, 2) == "\\u") {
      const std::size_t keep = pos_;
      pos_ += 2;
      const unsigned lo = hex4();
      if (lo >= 0xDC00 && lo <= 0xDFFF) return 0x10000 + ((hi - 0xD800) << 10) + (lo - 0xDC00);
      pos_ = keep;
    }
    return 0xFFFD;
  }
  static void append_utf8(std::string& out, unsigned cp) {
    if (cp < 0x80) {
      out += static_cast<char>(cp);
    } else if (cp < 0x800) {
      out += static_cast<char>(0xC0 | (cp >> 6));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    } else if (cp < 0x10000) {
      out += static_cast<char>(0xE0 | (cp >> 12));
      out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    } else {
      out += static_cast<char>(0xF0 | (cp >> 18));
      out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
      out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    }
  }

  const std::string& path_;
  std::string_view s_;
  std::size_t pos_ = 0;
};

} // namespace

JsonValue parse_json(const std::string& path, std::string_view text) {
  return JsonParser(path, text).document();
}

void JsonDocument::fail(const JsonValue& where, const std::string& msg) const {
  const LineCol at = line_col(text_, where.offset);
  fail_at_line(path_, at.line, at.column, msg);
}

const JsonValue& JsonDocument::member(const JsonValue& obj, const char* key, JsonValue::Kind kind,
                                      const char* what) const {
  const JsonValue* v = optional_member(obj, key, kind, what);
  if (!v) fail(obj, std::string("missing \"") + key + "\"");
  return *v;
}

const JsonValue* JsonDocument::optional_member(const JsonValue& obj, const char* key,
                                               JsonValue::Kind kind, const char* what) const {
  const JsonValue* v = obj.find(key);
  if (v && v->kind != kind) fail(*v, std::string("\"") + key + "\" must be " + what);
  return v;
}

} // namespace frethand::io
