// The JSON of `frethand notes FILE --json`, one line:
//   {"tuning":[...], "track_tunings":[[...], ...], "tempo_bpm":B, "played_bars":[...],
//    "notes":[{"string":S,"fret":F,"pitch":P,"onset":s,"duration":s,"finger":null|0..4,"track":T,
//    "bar":B,"techniques":[...]}]}
// played_bars: the written bars in the order they are played (empty: written order, one each).
// "track_capos":[...] follows track_tunings where a track has a capo (Score::track_capos: frets
// are written from it, and a tabbed note's pitch includes it); optional when read.
// string 1 = highest, 0 = a pitch-only note not on a string yet (fret 0); P the sounding MIDI
// pitch (-1: unknown); times in seconds; technique names from technique_name() (score.hpp); B the
// written bar (Note::bar: 0-based, -1 for formats without bars).
//
// The readers (reader.hpp) take this JSON back as a tab format (Format::notes_json), every member
// required and unknown members ignored: a file named *.notes.json, or any JSON object with
// "tuning" and "notes" and no JAMS "annotations". Times are read as written, not quantised; a
// note's string must exist in its track's tuning (track_tunings[track], or "tuning" when
// track_tunings is empty and the track is 0). "pitch" is optional (missing: the tuning's pitch
// of string and fret, with the capo); given with a string and fret it must be theirs; with a pitch,
// "string" and "fret" may be left out (or 0) for a note not on a string yet. What the JSON does not
// hold stays at Score's defaults: track names (empty, one per track), bend curves, voices, the
// written bars (so played_order() leaves the notes as they are) and the times of played_bars.
// Writing a read file again gives the same JSON.
#pragma once

#include <frethand/plan/score.hpp>

#include <string>
#include <vector>

namespace frethand::io {

std::string notes_json(const Score& score);

// The names of the techniques in `set`, in bit order.
std::vector<const char*> technique_names(Technique set);

} // namespace frethand::io
