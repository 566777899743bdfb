// Error helpers shared by the readers: every failure is one ParseError line (reader.hpp).
#pragma once

#include <frethand/io/reader.hpp>

#include <cstddef>
#include <string>

namespace frethand::io {

// "FILE: offset N: message" (binary formats).
[[noreturn]] void fail_at_offset(const std::string& path, std::size_t offset,
                                 const std::string& message);

// "FILE:LINE:COL: message" (text formats; LINE and COL start at 1).
[[noreturn]] void fail_at_line(const std::string& path, std::size_t line, std::size_t column,
                               const std::string& message);

} // namespace frethand::io
