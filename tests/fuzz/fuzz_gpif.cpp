// libFuzzer target: arbitrary bytes as score.gpif, the GPIF XML behind .gpx and .gp (reaching the
// XML mapping directly, without a container around it). Anything but a Score or a ParseError is
// a finding.
#include "gpif.hpp"

#include <frethand/io/reader.hpp>

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    (void)frethand::io::read_gpif("fuzz.gpif", std::vector<std::uint8_t>(data, data + size));
  } catch (const frethand::io::ParseError&) {
  }
  return 0;
}
