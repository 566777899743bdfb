// libFuzzer target for one reader of formats.hpp, chosen at compile time: FUZZ_READER is the
// function (read_musicxml, read_mxl, read_ascii_tab, read_alphatex, read_jams, read_notes_json,
// read_midi)
// and FUZZ_PATH the file name it reports. Anything but a Score or a ParseError (a crash, a
// sanitizer report, another exception, a hang, a huge allocation) is a finding.
#include "formats.hpp"

#include <cstddef>
#include <cstdint>

#if !defined(FUZZ_READER) || !defined(FUZZ_PATH)
#error "define FUZZ_READER and FUZZ_PATH (see tests/fuzz/CMakeLists.txt)"
#endif

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const frethand::io::Bytes bytes(data, data + size);
  try {
    (void)frethand::io::FUZZ_READER(FUZZ_PATH, bytes, {});
  } catch (const frethand::io::ParseError&) {
  }
  return 0;
}
