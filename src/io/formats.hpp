// Private: one reader function per format, called by read_score_from_bytes (reader.cpp) after
// detect_format. Each returns every track of the file (Note::track = 0-based track index in the
// file, Score::track_names / Score::track_tunings indexed the same way); reader.cpp applies
// ReadOptions::track and sorts. Errors: ParseError through errors.hpp.
//
// Owners: ascii_tab.cpp, musicxml.cpp (also .mxl), jams.cpp, alphatex.cpp = text-format reader.
// read_gp3/gp4/gp5/gpx/gp7 belong to the binary-format engineer: until their guitarpro*.cpp /
// gpx.cpp / gpif.cpp land they are defined in guitarpro_pending.cpp, which throws "format not
// supported yet"; delete that file when adding yours (src/io/CMakeLists.txt globs *.cpp, so no
// CMake edit is needed). zip.hpp has the zip reader for `.gp`.
#pragma once

#include <frethand/io/reader.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace frethand::io {

using Bytes = std::vector<std::uint8_t>;

Score read_ascii_tab(const std::string& path, const Bytes& bytes, const ReadOptions& options);
Score read_musicxml(const std::string& path, const Bytes& bytes, const ReadOptions& options);
Score read_mxl(const std::string& path, const Bytes& bytes, const ReadOptions& options);
Score read_jams(const std::string& path, const Bytes& bytes, const ReadOptions& options);
Score read_alphatex(const std::string& path, const Bytes& bytes, const ReadOptions& options);
// The JSON of `frethand notes --json` (notes_json.hpp), read in notes_json.cpp.
Score read_notes_json(const std::string& path, const Bytes& bytes, const ReadOptions& options);
// Standard MIDI Files (midi.cpp): pitch-only notes of one track.
Score read_midi(const std::string& path, const Bytes& bytes, const ReadOptions& options);

Score read_gp3(const std::string& path, const Bytes& bytes, const ReadOptions& options);
Score read_gp4(const std::string& path, const Bytes& bytes, const ReadOptions& options);
Score read_gp5(const std::string& path, const Bytes& bytes, const ReadOptions& options);
Score read_gpx(const std::string& path, const Bytes& bytes, const ReadOptions& options);
Score read_gp7(const std::string& path, const Bytes& bytes, const ReadOptions& options);

} // namespace frethand::io
