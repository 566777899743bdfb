// libFuzzer target: arbitrary bytes through the Guitar Pro 6 .gpx reader (BCFZ/BCFS container, then
// GPIF). Anything but a Score or a ParseError (a crash, a sanitizer report, another exception, a
// hang) is a finding.
#include "formats.hpp"

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    (void)frethand::io::read_gpx("fuzz.gpx", frethand::io::Bytes(data, data + size), {});
  } catch (const frethand::io::ParseError&) {
  }
  return 0;
}
