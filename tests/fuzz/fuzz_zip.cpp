// libFuzzer target: arbitrary bytes through the zip reader (the container of .gp and .mxl):
// list the entries and extract each one. Anything but data or a ParseError is a finding.
#include "zip.hpp"

#include <frethand/io/reader.hpp>

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::vector<std::uint8_t> archive(data, data + size);
  try {
    for (const std::string& name : frethand::io::zip_entry_names(archive, "fuzz.zip")) {
      try {
        (void)frethand::io::zip_extract(archive, name, "fuzz.zip");
      } catch (const frethand::io::ParseError&) {
      }
    }
  } catch (const frethand::io::ParseError&) {
  }
  return 0;
}
