// Small text helpers for the text-format readers: positions for error messages and strict
// number parsing (no locale, no NaN/inf, range-checked).
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace frethand::io {

struct LineCol {
  std::size_t line = 1;
  std::size_t column = 1;
};

// 1-based line and column of byte `offset` in `text` (columns count bytes).
LineCol line_col(std::string_view text, std::size_t offset);

// The whole of `s` (surrounding white space allowed) as an integer / a finite decimal number;
// nullopt for anything else or out of [lo, hi].
std::optional<long> parse_int(std::string_view s, long lo, long hi);
std::optional<double> parse_decimal(std::string_view s, double lo, double hi);

// Lower-case ASCII copy.
std::string ascii_lower(std::string_view s);

} // namespace frethand::io
