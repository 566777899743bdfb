#include "errors.hpp"

#include <cstdio>

namespace frethand::io {
namespace {
// Error messages quote bytes from the file (names, version strings); control characters are
// written as \xNN so that every error stays one printable line.
std::string one_line(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", u);
      out += buf;
    } else {
      out += c;
    }
  }
  return out;
}
} // namespace

void fail_at_offset(const std::string& path, std::size_t offset, const std::string& message) {
  throw ParseError(one_line(path + ": offset " + std::to_string(offset) + ": " + message));
}

void fail_at_line(const std::string& path, std::size_t line, std::size_t column,
                  const std::string& message) {
  throw ParseError(
      one_line(path + ":" + std::to_string(line) + ":" + std::to_string(column) + ": " + message));
}

} // namespace frethand::io
