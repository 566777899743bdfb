// Tab readers (frethand::io): real tab files into one Score (score.hpp).
// Each format lives in its own source file under src/io/; this header is the one entry point.
#pragma once

#include <frethand/plan/score.hpp>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace frethand::io {

// Every malformed, truncated or hostile input ends in this exception, whose what() is one line:
//   "FILE:LINE:COL: message"   for text formats
//   "FILE: offset N: message"  for binary formats
class ParseError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

enum class Format {
  unknown,
  ascii_tab,
  musicxml,
  mxl,
  gp3,
  gp4,
  gp5,
  gpx,
  gp7,
  jams,
  alphatex,
  notes_json, // what `frethand notes --json` writes (notes_json.hpp)
  midi,       // Standard MIDI File, formats 0 and 1: pitch-only notes (string 0)
};

const char* format_name(Format f);

struct ReadOptions {
  // -1: all stringed tracks (MIDI: the first guitar track); otherwise the 0-based track index
  int track = -1;
  double tempo_bpm = 0; // > 0 overrides the tempo for formats without one (ASCII tab)
  // Where a reader reports what it read otherwise than written or left out (MIDI: notes that
  // never end, tracks not read), one line each without the file name; nullptr: not reported.
  std::vector<std::string>* warnings = nullptr;
};

// Picks the format from the content (magic bytes, root element) with the extension as a hint.
// JSON: a file named *.notes.json is notes JSON; otherwise a top-level object with "tuning" and
// "notes" and no "annotations" (JAMS' one required member) is notes JSON, any other object JAMS.
Format detect_format(const std::string& path, const std::vector<std::uint8_t>& bytes);

// Reads a file (throws ParseError, also for unreadable files) / a buffer named `path` in errors.
Score read_score(const std::string& path, const ReadOptions& options = {});
Score read_score_from_bytes(const std::string& path, const std::vector<std::uint8_t>& bytes,
                            const ReadOptions& options = {});

} // namespace frethand::io
