// Placeholder until the GPX and GP7 readers land (GP3-5: guitarpro.cpp) (see formats.hpp): the
// dispatch is wired, the formats are detected, and reading one says so plainly. Delete this file
// when they arrive.
#include "errors.hpp"
#include "formats.hpp"

namespace frethand::io {
namespace {
[[noreturn]] Score not_yet(const std::string& path, const char* format) {
  fail_at_offset(path, 0, std::string(format) + " format not supported yet");
}
} // namespace

Score read_gpx(const std::string& path, const Bytes&, const ReadOptions&) {
  not_yet(path, "Guitar Pro 6 (.gpx)");
}
Score read_gp7(const std::string& path, const Bytes&, const ReadOptions&) {
  not_yet(path, "Guitar Pro 7/8 (.gp)");
}

} // namespace frethand::io
