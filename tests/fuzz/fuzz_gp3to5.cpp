// libFuzzer target: arbitrary bytes through the Guitar Pro 3-5 reader (the version string picks
// GP3, GP4 or GP5). Anything but a Score or a ParseError (a crash, a sanitizer report, another
// exception, a hang) is a finding.
#include "formats.hpp"

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    (void)frethand::io::read_gp5("fuzz.gp5", frethand::io::Bytes(data, data + size), {});
  } catch (const frethand::io::ParseError&) {
  }
  return 0;
}
