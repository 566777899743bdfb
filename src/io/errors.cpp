#include "errors.hpp"

namespace frethand::io {

void fail_at_offset(const std::string& path, std::size_t offset, const std::string& message) {
  throw ParseError(path + ": offset " + std::to_string(offset) + ": " + message);
}

void fail_at_line(const std::string& path, std::size_t line, std::size_t column,
                  const std::string& message) {
  throw ParseError(path + ":" + std::to_string(line) + ":" + std::to_string(column) + ": " +
                   message);
}

} // namespace frethand::io
