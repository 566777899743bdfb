// Tab writers (frethand::io): a Score as MusicXML with a TAB staff, as alphaTex or as ASCII tab,
// each of which the readers (reader.hpp) and alphaTab read back with the same notes (string,
// fret, onset, duration; ASCII tab: its one-column-a-sixteenth timing, docs/ascii_tab.md).
//
// The notes are written as music (src/io/tab_layout.hpp): bars as the score plays them
// (Score::played_bars, else its written bars, else 4/4), time signatures from the bars'
// lengths, the tempo map, one part (MusicXML) or track (alphaTex) per track with its tuning,
// overlapping notes in voices, every length as plain, dotted, triplet or quintuplet values tied
// together; fingers, dead notes, hammer-ons, pull-offs, slides, vibrato and harmonics as marks.
// Frets are written as the score holds them, from each track's capo (Score::track_capos), which
// is written too: MusicXML <capo>, alphaTex \capo, an ASCII tab "Capo:" line (the first track's).
// Every note needs a tab (string_assignment.hpp
// places pitch-only notes); a note without one, or off its track's neck, is
// std::invalid_argument.
#pragma once

#include <frethand/plan/score.hpp>

#include <string>
#include <vector>

namespace frethand::io {

struct TabWriteOptions {
  std::string title = "frethand";
  int key_fifths = 0; // MusicXML key signature: sharps (> 0) or flats (< 0); spells the pitches
};

// What a writer could not write as the score has it, one line each (empty: nothing).
using TabWriteWarnings = std::vector<std::string>;

std::string write_musicxml_tab(const Score& score, const TabWriteOptions& options = {},
                               TabWriteWarnings* warnings = nullptr);

// alphaTex: \tempo, \track / \staff / \tuning per track, \ts where the bar length changes,
// `fret.string.duration` beats with {d}, {tu 3|5} and `-.string` ties, \voice per voice.
std::string write_alphatex(const Score& score, const TabWriteOptions& options = {},
                           TabWriteWarnings* warnings = nullptr);

// ASCII tab (docs/ascii_tab.md): a Tempo line, staff blocks of four bars with string labels, each
// column a sixteenth note; where notes fall between sixteenths (or a two-digit fret would run into
// the next note on its string) each sixteenth takes 2, 3, 4, 6 or 8 columns and the Tempo line
// is raised as much, so that the times stay. Only the first track, the first tempo and dead
// notes (x) are written; durations are the format's (until the next onset).
std::string write_ascii_tab(const Score& score, const TabWriteOptions& options = {},
                            TabWriteWarnings* warnings = nullptr);

} // namespace frethand::io
