// Placeholder while the JAMS readers are being written (same owner as
// this file); each definition moves to its own file and leaves this one.
#include "errors.hpp"
#include "formats.hpp"

namespace frethand::io {

Score read_jams(const std::string& path, const Bytes&, const ReadOptions&) {
  fail_at_line(path, 1, 1, "JAMS reader not available yet");
}

} // namespace frethand::io
