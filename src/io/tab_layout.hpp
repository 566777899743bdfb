// What the tab writers (tab_writer.hpp) share: a Score laid out as written music. Times become
// ticks (960 per quarter, alphaTab's) through the tempo map; bars come from the score (as played:
// Score::played_bars, else the written Score::bars, else 4/4); each track's notes become beats
// (the notes of one onset and one end on distinct strings) in as few voices as keep every voice's
// beats apart; each beat, rest and bar-crossing note is written as note values (plain, dotted,
// triplet or quintuplet, 128th up to whole) tied together, so that every onset and duration reads
// back exactly. A span no sum of those values fills (an odd number of ticks, a septuplet) moves
// to the nearest one that does, and is counted.
#pragma once

#include <frethand/plan/score.hpp>

#include <cstddef>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace frethand::io::layout {

inline constexpr long kTicksPerQuarter = 960;

// A written note value: `type` 1 (whole) .. 128, dots, and a tuplet `tuplet` in the time of
// `tuplet_normal` (3 in 2, 5 in 4; 0: none).
struct Value {
  int type = 4;
  int dots = 0;
  int tuplet = 0, tuplet_normal = 0;
  long ticks = kTicksPerQuarter;
};

// MusicXML's name of a type: "whole", "half", "quarter", "eighth", "16th" ... "128th".
const char* type_name(int type);

// The values a span of `ticks` is written as (longest first, plain before tuplets), memoised.
class ValueTable {
public:
  const std::vector<Value>& of(long ticks); // empty: no sum of values fills it
private:
  std::map<long, std::vector<Value>> known_;
  std::vector<long> cost_; // per span: the cost of its cheapest values
  std::vector<int> last_;  // per span: the last value of them (-1: none)
};

struct LaidNote {
  const Note* note = nullptr;
  bool tie_in = false;  // continues the note of the beat before
  bool tie_out = false; // continues in the next beat
};

// One written beat: its notes (none: a rest) for one value.
struct LaidBeat {
  long start = 0; // ticks from the bar's start
  Value value;
  std::vector<LaidNote> notes;
  double tempo = 0; // > 0: a tempo change at this beat (first voice only)
};

struct LaidBar {
  long start = 0, length = 0; // ticks
  int beats = 4, beat_type = 4;
  std::vector<std::vector<LaidBeat>> voices; // voice 0 fills the bar; others may be empty
};

struct LaidTrack {
  int track = 0;
  std::string name;
  std::vector<int> tuning; // string 1 first
  int capo = 0;            // the frets are written from it (Score::track_capos)
  std::vector<LaidBar> bars;
};

struct Layout {
  double bpm = 120; // at the start
  std::vector<LaidTrack> tracks;
  std::size_t moved = 0; // onsets or ends moved to a written value's boundary
};

// Throws std::invalid_argument for a note without a tab, a string its track lacks, a fret
// outside 0..99, or bars the values cannot fill.
Layout lay_out(const Score& score);

} // namespace frethand::io::layout
