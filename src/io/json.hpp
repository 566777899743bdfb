// A small JSON (RFC 8259) reader for the JAMS and notes JSON readers: a DOM of values that remember
// their byte offset, so that errors can name a line and column. Hostile-input rules: nesting is
// limited to kMaxJsonDepth, numbers must be finite, strings must be valid escapes; the DOM is
// linear in the input size.
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace frethand::io {

inline constexpr int kMaxJsonDepth = 256;

struct JsonValue {
  enum class Kind { null, boolean, number, string, array, object } kind = Kind::null;
  std::size_t offset = 0; // of the value's first byte
  bool boolean = false;
  double number = 0;
  std::string string;
  std::vector<JsonValue> items;                           // array
  std::vector<std::pair<std::string, JsonValue>> members; // object, in file order

  // The member named `key` (first occurrence), or nullptr; nullptr for non-objects.
  const JsonValue* find(std::string_view key) const;
};

// Parses `text` (the whole of it: one value, white space around). Throws ParseError
// "PATH:LINE:COL: message".
JsonValue parse_json(const std::string& path, std::string_view text);

// What the readers of a JSON format share: errors at a value's line and column, and required
// members of a given kind.
class JsonDocument {
public:
  JsonDocument(const std::string& path, std::string_view text) : path_(path), text_(text) {}

  [[noreturn]] void fail(const JsonValue& where, const std::string& msg) const;
  // Member `key` of `obj`, which must exist and be of `kind` (`what` names it in the error).
  const JsonValue& member(const JsonValue& obj, const char* key, JsonValue::Kind kind,
                          const char* what) const;
  // The same for a member that may be left out: nullptr when it is.
  const JsonValue* optional_member(const JsonValue& obj, const char* key, JsonValue::Kind kind,
                                   const char* what) const;

private:
  const std::string& path_;
  std::string_view text_;
};

} // namespace frethand::io
