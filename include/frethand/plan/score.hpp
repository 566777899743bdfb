// Score: what a tab file contains, in one format-independent model (docs/architecture.md §1,
// "Score").
// Every reader in frethand::io produces this; the goal track and the performers consume it.
//
// Conventions (docs/architecture.md §3): strings are numbered 1..N from the highest-pitched
// string; fret 0 is an open string; times are seconds; fingers 0 thumb, 1 index, 2 middle, 3 ring,
// 4 little.
#pragma once

#include <frethand/core/tuning.hpp>

#include <algorithm>
#include <cstdint>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

namespace frethand {

// Bit set of playing techniques carried by a note. Values are stable (they appear in JSON).
enum class Technique : std::uint32_t {
  none = 0,
  hammer_on = 1u << 0,    // legato to a higher fret: not re-picked
  pull_off = 1u << 1,     // legato to a lower fret
  slide_shift = 1u << 2,  // slide to the next note, which is re-picked
  slide_legato = 1u << 3, // slide to the next note, which is not re-picked
  slide_in_below = 1u << 4,
  slide_in_above = 1u << 5,
  slide_out_down = 1u << 6,
  slide_out_up = 1u << 7,
  bend = 1u << 8, // see Note::bend for the curve
  vibrato = 1u << 9,
  dead_note = 1u << 10, // muted: not a fretting goal
  harmonic = 1u << 11,
  let_ring = 1u << 12,
  palm_mute = 1u << 13,
  tapped = 1u << 14, // tapped by the right hand: not a fretting-hand goal
  grace = 1u << 15,
  tie_origin = 1u << 16, // this note was merged with tied continuations
};

constexpr Technique operator|(Technique a, Technique b) {
  return static_cast<Technique>(static_cast<std::uint32_t>(a) | static_cast<std::uint32_t>(b));
}
constexpr Technique operator&(Technique a, Technique b) {
  return static_cast<Technique>(static_cast<std::uint32_t>(a) & static_cast<std::uint32_t>(b));
}
inline Technique& operator|=(Technique& a, Technique b) { return a = a | b; }
constexpr bool has(Technique set, Technique t) { return (set & t) != Technique::none; }

// Stable names for JSON output, in bit order.
inline const char* technique_name(Technique t) {
  switch (t) {
  case Technique::hammer_on: return "hammer_on";
  case Technique::pull_off: return "pull_off";
  case Technique::slide_shift: return "slide_shift";
  case Technique::slide_legato: return "slide_legato";
  case Technique::slide_in_below: return "slide_in_below";
  case Technique::slide_in_above: return "slide_in_above";
  case Technique::slide_out_down: return "slide_out_down";
  case Technique::slide_out_up: return "slide_out_up";
  case Technique::bend: return "bend";
  case Technique::vibrato: return "vibrato";
  case Technique::dead_note: return "dead_note";
  case Technique::harmonic: return "harmonic";
  case Technique::let_ring: return "let_ring";
  case Technique::palm_mute: return "palm_mute";
  case Technique::tapped: return "tapped";
  case Technique::grace: return "grace";
  case Technique::tie_origin: return "tie";
  default: return "none";
  }
}

// A written pick stroke (a beat's up or down picking mark, or its brush): down runs towards
// string 1, as a downstroke does.
enum class PickStroke { none = 0, down, up };

inline const char* pick_stroke_name(PickStroke s) {
  return s == PickStroke::down ? "down" : s == PickStroke::up ? "up" : "none";
}

// One point of a bend curve: time as a fraction of the note's duration (0..1), pitch offset in
// semitones (a full-step bend is 2.0).
struct BendPoint {
  double position = 0.0;
  double semitones = 0.0;
};

struct Note {
  // 1 = highest-pitched string; 0 = not assigned yet (a pitch-only note: MIDI, MusicXML without
  // a TAB staff), whose fret is 0 too until a string assignment gives it a place on the neck.
  int string = 1;
  int fret = 0;     // 0 = open string; counted from the track's capo (Score::track_capos)
  double onset = 0; // seconds
  double duration = 0;
  std::optional<int> finger; // left-hand finger if the file says so: 0 thumb .. 4 little
  int track = 0;
  int voice = 0;
  Technique techniques = Technique::none;
  std::vector<BendPoint> bend; // empty unless has(techniques, Technique::bend)
  // The written bar (index into Score::bars) the note stands in, so that a viewer can follow the
  // tab through repeats (ASCII tab: its staff block); -1 for formats without bars (JAMS).
  int bar = -1;
  // MIDI note number of the sounding pitch, -1 = unknown. Readers of pitch-only formats set it;
  // for tabbed notes read_score() fills it from the track's tuning (tab_pitch()). Last, so that
  // aggregate initialisers written before it existed keep their meaning.
  int pitch = -1;
  // The right hand's marks where the file writes them: the beat's pick stroke, and the plucking
  // finger (0 thumb p, 1 index i, 2 middle m, 3 ring a, 4 little c).
  PickStroke pick_stroke = PickStroke::none;
  std::optional<int> right_finger;

  bool has_tab() const { return string > 0; }

  // A fretting-hand goal: a fretted, sounding note the left hand must press
  // (docs/architecture.md §3). A note without a string has no place on the neck yet.
  bool is_fretting_goal() const {
    return has_tab() && fret > 0 && !has(techniques, Technique::dead_note) &&
           !has(techniques, Technique::tapped);
  }
};

// Tempo change at an absolute time (seconds) and the score position (quarter notes) it starts at.
struct TempoChange {
  double time = 0;
  double quarter_position = 0;
  double bpm = 120;
};

// Jumps and their targets written on a bar; the bit of each is alphaTab's Direction value, and
// played_order.hpp resolves them as alphaTab's player does.
enum class BarMark : std::uint32_t {
  none = 0,
  fine = 1u << 0,
  segno = 1u << 1,
  segno_segno = 1u << 2,
  coda = 1u << 3,
  double_coda = 1u << 4,
  da_capo = 1u << 5,
  da_capo_al_coda = 1u << 6,
  da_capo_al_double_coda = 1u << 7,
  da_capo_al_fine = 1u << 8,
  dal_segno = 1u << 9,
  dal_segno_al_coda = 1u << 10,
  dal_segno_al_double_coda = 1u << 11,
  dal_segno_al_fine = 1u << 12,
  dal_segno_segno = 1u << 13,
  dal_segno_segno_al_coda = 1u << 14,
  dal_segno_segno_al_double_coda = 1u << 15,
  dal_segno_segno_al_fine = 1u << 16,
  to_coda = 1u << 17,
  to_double_coda = 1u << 18,
};
inline constexpr int kBarMarkCount = 19;

constexpr BarMark operator|(BarMark a, BarMark b) {
  return static_cast<BarMark>(static_cast<std::uint32_t>(a) | static_cast<std::uint32_t>(b));
}
constexpr BarMark operator&(BarMark a, BarMark b) {
  return static_cast<BarMark>(static_cast<std::uint32_t>(a) & static_cast<std::uint32_t>(b));
}
inline BarMark& operator|=(BarMark& a, BarMark b) { return a = a | b; }
constexpr bool has(BarMark set, BarMark m) { return (set & m) != BarMark::none; }

// How a mark is written on the page, for messages ("D.S. al Coda", "To Coda").
inline const char* bar_mark_name(BarMark m) {
  switch (m) {
  case BarMark::fine: return "Fine";
  case BarMark::segno: return "Segno";
  case BarMark::segno_segno: return "Segno Segno";
  case BarMark::coda: return "Coda";
  case BarMark::double_coda: return "Double Coda";
  case BarMark::da_capo: return "D.C.";
  case BarMark::da_capo_al_coda: return "D.C. al Coda";
  case BarMark::da_capo_al_double_coda: return "D.C. al Double Coda";
  case BarMark::da_capo_al_fine: return "D.C. al Fine";
  case BarMark::dal_segno: return "D.S.";
  case BarMark::dal_segno_al_coda: return "D.S. al Coda";
  case BarMark::dal_segno_al_double_coda: return "D.S. al Double Coda";
  case BarMark::dal_segno_al_fine: return "D.S. al Fine";
  case BarMark::dal_segno_segno: return "D.S.S.";
  case BarMark::dal_segno_segno_al_coda: return "D.S.S. al Coda";
  case BarMark::dal_segno_segno_al_double_coda: return "D.S.S. al Double Coda";
  case BarMark::dal_segno_segno_al_fine: return "D.S.S. al Fine";
  case BarMark::to_coda: return "To Coda";
  case BarMark::to_double_coda: return "To Double Coda";
  default: return "none";
  }
}

// A tempo mark inside a bar: `offset` quarter notes after the bar's start.
struct BarTempo {
  double offset = 0;
  double bpm = 120;
};

// One written bar (a measure of all tracks), in the order the file writes them. Readers of
// formats with bars fill Score::bars; played_order() (played_order.hpp) unrolls the repeats,
// endings and jumps into the order they are played.
struct Bar {
  double quarter_position = 0; // start in written order, quarter notes (Score::tempo_map's axis)
  double quarters = 4;         // length in quarter notes (a pickup bar: what it holds)
  bool repeat_start = false;
  int repeat_count = 0;      // > 0: a repeat closes here; its section plays this many times
  std::uint32_t endings = 0; // an alternate ending: bit k set = played on pass k + 1
  BarMark marks = BarMark::none;
  std::vector<BarTempo> tempos; // every tempo written in the bar, in order (a repeat replays them)
};

// One bar as played: which written bar, from when.
struct PlayedBar {
  int bar = 0;
  double onset = 0;            // seconds
  double quarter_position = 0; // quarter notes from the start of the performance
};

struct Score {
  // MIDI per string, string 1 first.
  std::vector<int> tuning = {kStandardTuning.begin(), kStandardTuning.end()};
  std::vector<TempoChange> tempo_map = {TempoChange{}};
  std::vector<Note> notes; // sorted by (onset, string) after sort_notes()
  std::vector<std::string> track_names;
  // Tuning of each track (index = Note::track), string 1 first; `tuning` is the first stringed
  // track's (or the one chosen with ReadOptions::track). Empty for a track without strings.
  std::vector<std::vector<int>> track_tunings;
  // The capo of each track (index = Note::track; missing: none), as GP3-5, GPIF, MusicXML
  // (<capo>) and alphaTex (\capo) write it: frets count from the capo (0 = the open string under
  // it), so a tabbed note sounds its string's open pitch + capo + fret (tab_pitch()). The hand
  // presses frets from the nut: frets_from_nut() converts a score for it.
  std::vector<int> track_capos;
  // The written bars (empty for formats without bars); Note::bar indexes them.
  std::vector<Bar> bars;
  // Empty while the notes are in written order; played_order() lists the bars it played.
  std::vector<PlayedBar> played_bars;

  int string_count() const { return static_cast<int>(tuning.size()); }
  // Pitch-only notes, which a string assignment must place before the score can be played.
  std::size_t notes_without_tab() const {
    return static_cast<std::size_t>(
        std::count_if(notes.begin(), notes.end(), [](const Note& n) { return !n.has_tab(); }));
  }
  double initial_bpm() const { return tempo_map.empty() ? 120.0 : tempo_map.front().bpm; }
  double end_time() const {
    double end = 0;
    for (const Note& n : notes) end = std::max(end, n.onset + n.duration);
    return end;
  }
  // Plays the score at `bpm`: its first tempo becomes bpm, later tempo changes keep their
  // ratio to it, and every time scales accordingly.
  void retime_to_bpm(double bpm) {
    if (!(bpm > 0) || !(initial_bpm() > 0)) return;
    const double factor = initial_bpm() / bpm; // new seconds per old second
    for (Note& n : notes) n.onset *= factor, n.duration *= factor;
    for (TempoChange& t : tempo_map) t.time *= factor, t.bpm /= factor;
    for (Bar& b : bars)
      for (BarTempo& t : b.tempos) t.bpm /= factor;
    for (PlayedBar& p : played_bars) p.onset *= factor;
  }
  void sort_notes() {
    std::stable_sort(notes.begin(), notes.end(), [](const Note& a, const Note& b) {
      return std::tie(a.onset, a.string) < std::tie(b.onset, b.string);
    });
  }
};

// The tuning a note's string counts on: its track's (Score::track_tunings), else Score::tuning.
inline const std::vector<int>& tuning_of_track(const Score& score, int track) {
  if (track >= 0 && static_cast<std::size_t>(track) < score.track_tunings.size() &&
      !score.track_tunings[track].empty())
    return score.track_tunings[track];
  return score.tuning;
}

// The capo of a track (Score::track_capos), 0 for none.
inline int capo_of_track(const Score& score, int track) {
  return track >= 0 && static_cast<std::size_t>(track) < score.track_capos.size()
             ? score.track_capos[static_cast<std::size_t>(track)]
             : 0;
}

// The sounding MIDI pitch of a tabbed note (its string's open pitch + its track's capo + fret),
// -1 for a note without a tab or on a string its tuning lacks.
inline int tab_pitch(const Score& score, const Note& note) {
  if (!note.has_tab()) return -1;
  const std::vector<int>& tuning = tuning_of_track(score, note.track);
  if (static_cast<std::size_t>(note.string) > tuning.size()) return -1;
  return tuning[note.string - 1] + capo_of_track(score, note.track) + note.fret;
}

// The fret the hand presses for a fret written from a capo at `capo`: counted from the nut; an
// open string under the capo stays 0 (open: the capo sounds it, no finger presses it).
inline int fret_from_nut(int written_fret, int capo) {
  return written_fret > 0 ? written_fret + capo : 0;
}

// The score as the fretting hand plays it: every tabbed note's fret from the nut
// (fret_from_nut()), its pitch kept (filled from the tab first where unknown), and
// Score::track_capos cleared, as no fret is written from a capo any more. Everything that moves
// the hand (fingering, goals, performers, metrics) reads frets this way; a second call changes
// nothing.
inline void frets_from_nut(Score& score) {
  for (Note& n : score.notes) {
    if (!n.has_tab()) continue;
    if (n.pitch < 0) n.pitch = tab_pitch(score, n);
    n.fret = fret_from_nut(n.fret, capo_of_track(score, n.track));
  }
  score.track_capos.clear();
}

} // namespace frethand
