// Private to the Guitar Pro readers (guitarpro.cpp for GP3-5, gpif.cpp for GPX and GP7/8): the
// song laid out the way the files store it (master bars; tracks -> staves -> bars -> voices ->
// beats -> notes), and one routine that turns it into a Score.
//
// Timing follows alphaTab 1.8.4's reading (docs/reader_differences.md), which is our oracle:
// 960 ticks per quarter, bars laid by time signature, grace beats stealing time from the
// previous beat (before-beat) or from their main beat (on-beat), ties merged into the origin note,
// tie and legato partners searched along the voice across at most 3 bars, tempo stepwise at each
// automation, a simile bar sounding the bar one (or, for a two-bar sign, two) before it, notes in
// written order with the repeats, endings and jumps recorded in Score::bars (played_order.hpp
// unrolls them).
//
// Where we differ from alphaTab's model on purpose (positions, times and fingers never do):
//  - dead notes stay in the Score (Technique::dead_note); the hand mutes with them;
//  - bend curves are the file's points (alphaTab simplifies recognised shapes, dropping e.g. the
//    moment a bend reaches full height);
//  - a beat's vibrato or right-hand tap marks every note of the beat;
//  - bounds for hostile files: partners searched at most 4096 beats away, missing bars padded
//    with at most 4 voices (alphaTab: bar 1's voice count; padded voices hold no notes), tempos
//    outside timing.hpp's kMinBpm..kMaxBpm ignored.
#pragma once

#include "simile.hpp"

#include <frethand/plan/score.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace frethand::io::gp {

constexpr std::int64_t kTicksPerQuarter = 960;

// Ticks of a note value written as its denominator (1 whole, 2 half, 4 quarter, ... ; -2 double
// whole, -4 quadruple whole) with `dots` augmentation dots and an optional tuplet num:den.
std::int64_t note_value_ticks(int denominator, int dots, int tuplet_num, int tuplet_den);

enum class Grace { none, before_beat, on_beat };
// Slides into the next note (which must exist); slides out of a note into nothing are techniques.
enum class SlideOut { none, shift, legato };

struct GpNote {
  int string = 1; // 1 = highest-pitched string of the staff
  int fret = 0;
  int finger = -1;       // left hand: -1 none, 0 thumb .. 4 little
  int right_finger = -1; // right hand: -1 none, 0 thumb (p) .. 4 little (c)
  bool tie_destination = false;
  bool dead = false;
  bool hopo_origin = false; // hammer-on or pull-off to the next note on the string
  SlideOut slide_out = SlideOut::none;
  // Flags read straight from the file (vibrato, harmonic, let ring, palm mute, slide in/out,
  // tapped); legato direction, tie, bend and grace are added by build_score.
  Technique techniques = Technique::none;
  std::vector<BendPoint> bend;
};

// The slide bit field GP5 and GPIF share: 1 shift, 2 legato, 4 out downwards, 8 out upwards
// (first set bit wins), 16 in from below, 32 in from above.
void apply_slide_flags(GpNote& note, long flags);

struct GpBeat {
  std::int64_t ticks = kTicksPerQuarter; // written length; grace beats get theirs in build_score
  bool whole = false;                    // written as a whole note: a lone whole rest fills its bar
  bool empty = false; // an "empty" beat (not even a rest): its notes do not sound
  Grace grace = Grace::none;
  Technique techniques = Technique::none;    // applied to every note of the beat (vibrato, tap)
  PickStroke pick_stroke = PickStroke::none; // the pick stroke mark, else the brush's direction
  int tempo_slot = -1; // index into its master bar's tempo list, placed at this beat's onset
  std::vector<GpNote> notes;
};

struct GpVoice {
  std::vector<GpBeat> beats;
};
struct GpBar {
  std::vector<GpVoice> voices;
  Simile simile = Simile::none; // simile.hpp
};

struct GpStaff {
  std::vector<int> tuning; // MIDI per string, string 1 (highest) first; empty: not stringed
  int capo = 0;            // the fret the capo sits at (frets are written from it)
  bool percussion = false;
  std::vector<GpBar> bars; // one per master bar (build_score pads missing ones)
};

struct GpTrack {
  std::string name;
  std::vector<GpStaff> staves;
};

struct GpTempo {
  double bpm = 120;
  double ratio = 0; // position in the bar as a fraction of its length (unless placed by a beat)
};

struct GpMasterBar {
  int numerator = 4;
  int denominator = 4;
  bool anacrusis = false; // a pickup bar lasts as long as its longest voice
  std::vector<GpTempo> tempos;
  bool repeat_start = false;
  int repeat_count = 0;      // > 0: a repeat closes here, played this many times
  std::uint32_t endings = 0; // bit k: an alternate ending played on pass k + 1
  BarMark marks = BarMark::none;
};

struct GpSong {
  std::string path; // for error messages
  std::vector<GpMasterBar> master_bars;
  std::vector<GpTrack> tracks;
};

// All tracks of the song as a Score (Note::track = index in song.tracks, Score::track_names and
// track_tunings indexed the same way). The readers bound the song's size before calling this.
Score build_score(GpSong song);

} // namespace frethand::io::gp
