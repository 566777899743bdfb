// A small JSON (RFC 8259) reader for the JAMS reader: a DOM of values that remember their byte
// offset, so that errors can name a line and column. Hostile-input rules: nesting is limited to
// kMaxJsonDepth, numbers must be finite, strings must be valid escapes; the DOM is linear in the
// input size.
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

} // namespace frethand::io
