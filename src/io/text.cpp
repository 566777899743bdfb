#include "text.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>

namespace frethand::io {

LineCol line_col(std::string_view text, std::size_t offset) {
  LineCol at;
  const std::size_t end = std::min(offset, text.size());
  for (std::size_t i = 0; i < end; ++i) {
    if (text[i] == '\n') {
      ++at.line;
      at.column = 1;
    } else {
      ++at.column;
    }
  }
  return at;
}

namespace {
std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}
// Trims `s` and consumes a leading sign; true when it was '-'.
bool take_sign(std::string_view& s) {
  s = trim(s);
  const bool negative = !s.empty() && s.front() == '-';
  if (!s.empty() && (s.front() == '-' || s.front() == '+')) s.remove_prefix(1);
  return negative;
}
} // namespace

std::optional<long> parse_int(std::string_view s, long lo, long hi) {
  const bool negative = take_sign(s);
  if (s.empty() || s.size() > 12) return std::nullopt;
  long v = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return std::nullopt;
    v = v * 10 + (c - '0');
  }
  if (negative) v = -v;
  if (v < lo || v > hi) return std::nullopt;
  return v;
}

std::optional<double> parse_decimal(std::string_view s, double lo, double hi) {
  const bool negative = take_sign(s);
  // digits [. digits], at most 30 characters: enough for any real file, no exponents.
  if (s.empty() || s.size() > 30) return std::nullopt;
  double v = 0, scale = 1;
  bool dot = false, digit = false;
  for (char c : s) {
    if (c == '.' && !dot) {
      dot = true;
    } else if (c >= '0' && c <= '9') {
      digit = true;
      if (dot) {
        scale /= 10;
        v += (c - '0') * scale;
      } else {
        v = v * 10 + (c - '0');
      }
    } else {
      return std::nullopt;
    }
  }
  if (!digit) return std::nullopt;
  if (negative) v = -v;
  if (!std::isfinite(v) || v < lo || v > hi) return std::nullopt;
  return v;
}

std::string ascii_lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

} // namespace frethand::io
