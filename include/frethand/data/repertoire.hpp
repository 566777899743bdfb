// Training repertoire (paper §5.1 and Table 1): Score generators
// for the kinds of takes the paper captured and more, a train/validation/test split without
// leakage, and the paper's augmentations (speed scaling of note groups, reversal) applied to a
// (Score, motion) pair.
//
// Everything is deterministic from a seed: random numbers come from std::mt19937_64 (whose output
// the standard fixes) through our own mappings, never from std::*_distribution (whose results
// differ between standard libraries).
//
// Offline code: it allocates freely.
#pragma once

#include <frethand/core/frames.hpp>
#include <frethand/core/hand.hpp>
#include <frethand/plan/fingering.hpp>
#include <frethand/plan/score.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace frethand {

// Deterministic random numbers (identical on every platform for one seed).
class Rng {
public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}
  std::uint64_t next() { return engine_(); }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; } // [0, 1)
  int range(int lo, int hi) {                                                // inclusive
    return lo + static_cast<int>(uniform() * (hi - lo + 1));
  }
  double normal() { // Box-Muller
    const double u = 1.0 - uniform(), v = uniform();
    return std::sqrt(-2.0 * std::log(u)) * std::cos(2.0 * kPi * v);
  }
  template <class T> const T& pick(const std::vector<T>& v) {
    return v[static_cast<std::size_t>(range(0, static_cast<int>(v.size()) - 1))];
  }

private:
  std::mt19937_64 engine_;
};

// A seed for item `index` of a stream seeded with `seed` (splitmix64 finaliser).
inline std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t index) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (index + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

namespace repertoire {

constexpr int kMaxFret = 15; // the repertoire stays below the 15th fret

// Pitch-class names, flats as in the paper's tables (C = 0).
constexpr const char* kKeyNames[12] = {"C",  "Db", "D",  "Eb", "E",  "F",
                                       "Gb", "G",  "Ab", "A",  "Bb", "B"};
inline int key_from_name(const std::string& name) {
  for (int k = 0; k < 12; ++k)
    if (name == kKeyNames[k]) return k;
  throw std::invalid_argument("unknown key name '" + name + "'");
}
// Key signature of each major key (sharps > 0, flats < 0), flats as in kKeyNames.
constexpr int kKeyFifths[12] = {0, -5, 2, -3, 4, -1, -6, 1, -4, 3, -2, 5};
// The paper's Table 4 keys: never in training (the unseen scales of the Table 4 evaluation).
constexpr int kTable4Keys[6] = {4, 7, 11, 3, 6, 10}; // E, G, B, Eb, Gb, Bb
inline bool is_table4_key(int key) {
  return std::find(std::begin(kTable4Keys), std::end(kTable4Keys), key) != std::end(kTable4Keys);
}

struct Placed {
  int string = 1;
  int fret = 0;
  int finger = -1; // -1: let the fingering planner choose
  Technique technique = Technique::none;
};

// Notes struck together (one note, or a chord) and how long they last, in beats (quarter notes).
// `hold` > beats keeps the notes sounding past the next event (arpeggiated chords).
struct Event {
  std::vector<Placed> notes;
  double beats = 0.5;
  double hold = 0; // 0: sound for `beats`
};

// Events one after another at a constant tempo (one quarter = 60/bpm s), the first at `lead_in`
// seconds: a capture take starts with the hand at rest, not already pressing.
inline Score empty_score(double bpm) {
  Score score;
  score.tuning.assign(std::begin(kStandardTuning), std::end(kStandardTuning));
  score.tempo_map = {TempoChange{0.0, 0.0, bpm}};
  score.track_names = {"guitar"};
  score.track_tunings = {score.tuning};
  return score;
}

// An event without notes is a rest.
inline Score make_score(const std::vector<Event>& events, double bpm, double lead_in = 1.0) {
  Score score = empty_score(bpm);
  const double beat = 60.0 / bpm;
  double t = lead_in;
  for (const Event& e : events) {
    for (const Placed& p : e.notes) {
      Note n;
      n.string = p.string;
      n.fret = p.fret;
      n.onset = t;
      n.duration = beat * std::max(e.beats, e.hold);
      if (p.finger >= 0) n.finger = p.finger;
      n.techniques = p.technique;
      score.notes.push_back(n);
    }
    t += beat * e.beats;
  }
  score.sort_notes();
  return score;
}

inline int pitch_of(int string, int fret) { return kStandardTuning[string - 1] + fret; }

// Major scale in one position (paper Table 1, "Maj." takes): the index finger at fret `position`,
// the hand covering frets position-1 (index stretch) .. position+3 (pinky). Each pitch goes on
// the lowest-pitched string that reaches it inside that box (stay on a string as long as the box
// allows: the usual position fingering). Fretted notes only. Ascending, `octaves` octaves from
// the lowest root in the box on string 6 (else 5); empty if some pitch does not fit the box.
inline std::vector<Placed> major_scale_in_position(int key, int position, int octaves) {
  constexpr int kSteps[7] = {0, 2, 4, 5, 7, 9, 11};
  const int lo = std::max(1, position - 1), hi = position + 3;
  int root = -1;
  for (int s : {6, 5}) {
    for (int f = lo; f <= hi && root < 0; ++f)
      if (pitch_of(s, f) % 12 == key) root = pitch_of(s, f);
    if (root >= 0) break;
  }
  if (root < 0) return {};
  std::vector<Placed> out;
  for (int i = 0; i <= 7 * octaves; ++i) {
    const int pitch = root + 12 * (i / 7) + kSteps[i % 7];
    Placed p;
    p.string = 0;
    for (int s = 6; s >= 1 && p.string == 0; --s) {
      const int f = pitch - kStandardTuning[s - 1];
      if (f >= lo && f <= hi) p = Placed{s, f, -1};
    }
    if (p.string == 0) return {};
    out.push_back(p);
  }
  return out;
}

// The lowest position (1..12) at which `octaves` octaves of the key fit the position box.
inline int first_scale_position(int key, int octaves, int from = 1) {
  for (int p = std::max(from, 1); p <= kMaxFret - 3; ++p)
    if (!major_scale_in_position(key, p, octaves).empty()) return p;
  return 0;
}

// Up and down once, the top note not repeated.
inline std::vector<Placed> up_and_down(const std::vector<Placed>& up) {
  std::vector<Placed> out = up;
  for (std::size_t i = up.size() - 1; i-- > 0;) out.push_back(up[i]);
  return out;
}

inline void append_single_notes(std::vector<Event>& events, const std::vector<Placed>& notes,
                                double beats) {
  for (const Placed& p : notes) events.push_back(Event{{p}, beats, 0});
}

// A Table 4 evaluation scale (§6.3): two octaves up and down in the lowest position that holds
// them, eighth notes from time 0, fretted notes only.
inline Score table4_scale(int key, double bpm) {
  std::vector<Event> events;
  append_single_notes(
      events, up_and_down(major_scale_in_position(key, first_scale_position(key, 2), 2)), 0.5);
  return make_score(events, bpm, 0.0);
}

// Spider / chromatic exercise (paper's "Exercise 1a/1b"): four frets of a position, one finger
// per fret in the order `order` (a permutation of 0..3, finger = 1 + offset), on every string
// from 6 to 1 and back, the position moving one fret up the neck `span` times and back down.
inline std::vector<Event> spider_exercise(const std::array<int, 4>& order, int start, int span,
                                          double beats) {
  std::vector<Event> events;
  std::vector<int> positions;
  for (int p = start; p <= start + span; ++p) positions.push_back(p);
  for (int p = start + span - 1; p >= start; --p) positions.push_back(p);
  for (int p : positions) {
    for (int pass = 0; pass < 2; ++pass) {
      for (int k = 0; k < 6; ++k) {
        const int s = pass == 0 ? 6 - k : 1 + k;
        for (int i = 0; i < 4; ++i) {
          const int offset = pass == 0 ? order[i] : order[3 - i];
          events.push_back(Event{{Placed{s, p + offset, offset + 1}}, beats, 0});
        }
      }
    }
  }
  return events;
}

// Index-ring / middle-pinky exercise (paper's "Exercise IR-MP"): on each string, alternate
// index (fret p) with ring (p+2), then middle (p+1) with pinky (p+3), `repeats` times each.
inline std::vector<Event> finger_pair_exercise(int position, int repeats, bool strings_down,
                                               double beats) {
  std::vector<Event> events;
  for (int k = 0; k < 6; ++k) {
    const int s = strings_down ? 6 - k : 1 + k;
    for (const auto& pair : {std::array<int, 2>{1, 3}, std::array<int, 2>{2, 4}})
      for (int r = 0; r < repeats; ++r)
        for (int finger : pair)
          events.push_back(Event{{Placed{s, position + finger - 1, finger}}, beats, 0});
  }
  return events;
}

// Random single notes ("Random 1-3"): a hand position that wanders (shifts of 1..4 frets now and
// then), notes inside its four frets on random strings, mixed note lengths.
inline std::vector<Event> random_notes(Rng& rng, int count) {
  std::vector<Event> events;
  int position = rng.range(1, 12);
  const std::vector<double> lengths = {0.25, 0.5, 0.5, 0.5, 1.0};
  for (int i = 0; i < count; ++i) {
    if (rng.uniform() < 0.15) {
      const int shift = rng.range(1, 4) * (rng.uniform() < 0.5 ? -1 : 1);
      position = std::clamp(position + shift, 1, 12);
    }
    events.push_back(
        Event{{Placed{rng.range(1, 6), position + rng.range(0, 3), -1}}, rng.pick(lengths), 0});
  }
  return events;
}

// Common two-note shapes ("2 Chords"): (lower string, fret) with a partner `dstring` strings
// higher in pitch and `dfret` frets away (power chords, octaves, thirds, sixths, ...).
inline std::vector<Event> two_note_chords(Rng& rng, int count) {
  constexpr int kShapes[][2] = {{1, 2}, {2, 2}, {1, 1}, {2, 1}, {1, -1}, {2, -1}, {1, 2}};
  std::vector<Event> events;
  const std::vector<double> lengths = {0.5, 1.0, 1.0, 2.0};
  for (int i = 0; i < count; ++i) {
    const auto& shape = kShapes[rng.range(0, 6)];
    const int low = rng.range(1 + shape[0], 6);
    const int fret = rng.range(2, 12);
    events.push_back(Event{{Placed{low, fret, -1}, Placed{low - shape[0], fret + shape[1], -1}},
                           rng.pick(lengths),
                           0});
  }
  return events;
}

// Chord shapes: frets per string 1..6, -1 = not played, 0 = open; barre shapes are relative to
// the barre fret (added to every entry >= 0).
struct ChordShape {
  const char* name;
  std::array<int, 6> frets;
  bool barre;
};
inline const std::vector<ChordShape>& chord_shapes() {
  static const std::vector<ChordShape> shapes = {
      {"C", {0, 1, 0, 2, 3, -1}, false},      {"A", {0, 2, 2, 2, 0, -1}, false},
      {"G", {3, 0, 0, 0, 2, 3}, false},       {"E", {0, 0, 1, 2, 2, 0}, false},
      {"D", {2, 3, 2, 0, -1, -1}, false},     {"Am", {0, 1, 2, 2, 0, -1}, false},
      {"Em", {0, 0, 0, 2, 2, 0}, false},      {"Dm", {1, 3, 2, 0, -1, -1}, false},
      {"E-barre", {0, 0, 1, 2, 2, 0}, true},  {"Em-barre", {0, 0, 0, 2, 2, 0}, true},
      {"A-barre", {0, 2, 2, 2, 0, -1}, true}, {"Am-barre", {0, 1, 2, 2, 0, -1}, true}};
  return shapes;
}

// A chord as notes: open shapes as they are, barre shapes moved to barre fret `at` (the open
// entries become the barre).
inline std::vector<Placed> chord_notes(const ChordShape& shape, int at) {
  std::vector<Placed> notes;
  for (int s = 6; s >= 1; --s) {
    const int f = shape.frets[s - 1];
    if (f < 0) continue;
    notes.push_back(Placed{s, shape.barre ? f + at : f, -1});
  }
  return notes;
}

// Open and barre chords, strummed (all notes at once).
inline std::vector<Event> chord_progression(Rng& rng, int count, bool barre) {
  std::vector<Event> events;
  const std::vector<double> lengths = {1.0, 2.0, 2.0, 4.0};
  for (int i = 0; i < count; ++i) {
    const auto& shapes = chord_shapes();
    const ChordShape& shape = shapes[rng.range(barre ? 8 : 0, barre ? 11 : 7)];
    events.push_back(Event{chord_notes(shape, rng.range(1, 10)), rng.pick(lengths), 0});
  }
  return events;
}

// Arpeggios: a chord's notes one at a time, low to high and back, each ringing until the chord
// changes (the hand holds the shape).
inline std::vector<Event> arpeggios(Rng& rng, int count) {
  std::vector<Event> events;
  const auto& shapes = chord_shapes();
  for (int i = 0; i < count; ++i) {
    const std::vector<Placed> up = chord_notes(shapes[rng.range(0, 11)], rng.range(1, 10));
    const std::vector<Placed> seq = up_and_down(up);
    for (std::size_t k = 0; k < seq.size(); ++k)
      events.push_back(Event{{seq[k]}, 0.5, 0.5 * static_cast<double>(seq.size() - k)});
  }
  return events;
}

// ---- Kinds beyond the paper's exercises: what a guitarist plays in songs ----

// The fingers the planner gives a chord struck at once, written onto its notes. A strum or a
// picked pattern sounds the chord's notes a few ms or an eighth apart, which the planner sees as
// one-note events and would finger one by one (reusing a finger that still holds a note), while
// a guitarist forms the whole shape before the right hand reaches the strings.
inline std::vector<Placed> fingered_chord(std::vector<Placed> notes) {
  const Score chord = make_score({Event{notes, 1.0, 0}}, 60.0, 0.0);
  const Fingering fingering = plan_fingering(chord);
  for (Placed& p : notes)
    for (std::size_t i = 0; i < chord.notes.size(); ++i)
      if (p.fret > 0 && chord.notes[i].string == p.string) p.finger = fingering.finger_of_note[i];
  return notes;
}

// Shapes without open strings, frets of strings 1..6 relative to a base fret (-1 = not played),
// that a guitarist moves along the neck: power chords (root on string 6 or 5, fifth, with or
// without the octave), major and minor triads in their three inversions on the string sets 3-2-1
// and 4-3-2, and the barre shapes of chord_shapes(). Entries stay within 2 frets of the base.
inline const std::vector<std::array<int, 6>>& movable_shapes() {
  static const std::vector<std::array<int, 6>> shapes = [] {
    std::vector<std::array<int, 6>> s = {
        {-1, -1, -1, 2, 2, 0},  {-1, -1, 2, 2, 0, -1}, {-1, -1, -1, -1, 2, 0},
        {-1, -1, -1, 2, 0, -1}, {0, 2, 2, -1, -1, -1}, {0, 0, 1, -1, -1, -1},
        {0, 1, 0, -1, -1, -1},  {0, 1, 2, -1, -1, -1}, {0, 0, 0, -1, -1, -1},
        {0, 2, 1, -1, -1, -1},  {-1, 0, 1, 2, -1, -1}, {-1, 1, 0, 2, -1, -1},
        {-1, 0, 0, 0, -1, -1},  {-1, 0, 0, 2, -1, -1}, {-1, 1, 0, 1, -1, -1},
        {-1, 0, 1, 1, -1, -1}};
    for (const ChordShape& c : chord_shapes())
      if (c.barre) s.push_back(c.frets);
    return s;
  }();
  return shapes;
}

inline std::vector<Placed> shape_notes(const std::array<int, 6>& frets, int base) {
  std::vector<Placed> notes;
  for (int s = 6; s >= 1; --s)
    if (frets[static_cast<std::size_t>(s - 1)] >= 0)
      notes.push_back(Placed{s, frets[static_cast<std::size_t>(s - 1)] + base, -1});
  return notes;
}

// A movable shape walking along the neck: mostly the same shape moved 1-5 frets (turning back at
// either end of frets 1..kMaxFret), now and then a new shape anywhere, as riffs and rhythm parts
// move one grip.
struct ShapeWalk {
  int shape = -1; // index into movable_shapes(); -1 before the first chord
  int base = 1;
  std::vector<Placed> next(Rng& rng) {
    const int top = kMaxFret - 2; // the shapes reach 2 frets above their base
    if (shape < 0 || rng.uniform() < 0.3) {
      shape = rng.range(0, static_cast<int>(movable_shapes().size()) - 1);
      base = rng.range(1, top);
    } else {
      const int shift = rng.range(1, 5) * (rng.uniform() < 0.5 ? -1 : 1);
      base = base + shift >= 1 && base + shift <= top ? base + shift : base - shift;
      base = std::clamp(base, 1, top);
    }
    return shape_notes(movable_shapes()[static_cast<std::size_t>(shape)], base);
  }
};

// Chords moving over the whole neck, struck together: the "chords" kind's open and barre
// progressions stay low (barre frets 1..10); here shapes move up to fret kMaxFret.
inline std::vector<Event> moving_chords(Rng& rng, int count) {
  std::vector<Event> events;
  const std::vector<double> lengths = {1.0, 2.0, 2.0, 4.0};
  ShapeWalk walk;
  for (int i = 0; i < count; ++i) events.push_back(Event{walk.next(rng), rng.pick(lengths), 0});
  return events;
}

// Strum patterns of one 4/4 bar in eighths: D a down strum, U an up strum, - the strum before
// rings on, . a rest (the strumming hand damps the strings). Quarters, eighths, down-up and
// syncopated pop patterns, with and without rests.
inline const std::vector<std::string>& strum_patterns() {
  static const std::vector<std::string> patterns = {"D-D-D-D-", "DUDUDUDU", "D-DU-UDU", "D-D.D-DU",
                                                    "D---D-DU", "D.D.DUDU", "D-.UD-.U", "D---D---",
                                                    "D--UD-DU", "D.DU.UDU"};
  return patterns;
}

// Strummed chord progressions (rhythm guitar): a chord every 1-2 bars (open chords, or a
// ShapeWalk of power chords, triads and barre chords), one strum pattern per bar. A down strum
// sounds the chord from the lowest string up, an up strum its 3-4 highest strings from the top
// down; the strings sound 5-25 ms apart (at most 40 % of an eighth over the strum), as a pick
// crossing the strings does. A string rings until it is struck again, a rest damps it or the
// chord changes. The first strum is at 1 s, as make_score's.
inline Score strummed_progression(Rng& rng, int bars, double bpm) {
  Score score = empty_score(bpm);
  const double eighth = 30.0 / bpm;
  double t = 1.0;
  ShapeWalk walk;
  std::vector<Placed> chord;
  int bars_left = 0;
  std::array<int, 7> ringing; // per string 1..6: index of its ringing note in score.notes, or -1
  ringing.fill(-1);
  const auto damp = [&](double at) {
    for (int& i : ringing) {
      if (i < 0) continue;
      Note& n = score.notes[static_cast<std::size_t>(i)];
      n.duration = at - n.onset;
      i = -1;
    }
  };
  for (int bar = 0; bar < bars; ++bar) {
    if (bars_left == 0) {
      damp(t);
      chord = fingered_chord(
          rng.uniform() < 0.3
              ? chord_notes(chord_shapes()[static_cast<std::size_t>(rng.range(0, 7))], 0)
              : walk.next(rng));
      bars_left = rng.range(1, 2);
    }
    --bars_left;
    for (char c : rng.pick(strum_patterns())) {
      if (c == '.') damp(t);
      if (c == 'D' || c == 'U') {
        std::vector<Placed> hit = chord; // lowest string first
        if (c == 'U') {
          const int keep = std::min(static_cast<int>(hit.size()), rng.range(3, 4));
          hit.erase(hit.begin(), hit.end() - keep);
          std::reverse(hit.begin(), hit.end());
        }
        const double most = std::min(
            0.025, 0.4 * eighth / std::max<double>(1.0, static_cast<double>(hit.size() - 1)));
        const double step = 0.005 + std::max(0.0, most - 0.005) * rng.uniform();
        for (std::size_t k = 0; k < hit.size(); ++k) {
          const double onset = t + step * static_cast<double>(k);
          int& ring = ringing[static_cast<std::size_t>(hit[k].string)];
          if (ring >= 0) {
            Note& before = score.notes[static_cast<std::size_t>(ring)];
            before.duration = onset - before.onset;
          }
          Note n;
          n.string = hit[k].string;
          n.fret = hit[k].fret;
          n.onset = onset;
          if (hit[k].finger >= 0) n.finger = hit[k].finger;
          ring = static_cast<int>(score.notes.size());
          score.notes.push_back(n);
        }
      }
      t += eighth;
    }
  }
  damp(t);
  score.sort_notes();
  return score;
}

// Melodic phrases (the single-note lines of songs and solos): notes of a major or natural minor
// key with rhythm (sixteenths, at 140 BPM or slower, to half notes, dotted values) and rests.
// Each phrase of 2-4 bars stays in one hand position (index at fret p, frets p-1..p+3, open
// strings in the lowest positions), steps through the key with leaps now and then, and ends in a
// rest most of the time; the next phrase is 2-7 frets away, the positions touring the neck up and
// down (frets 0..kMaxFret), so the takes hold shifts of every size, played and rested.
inline std::vector<Event> melody_phrases(Rng& rng, int phrases, double bpm) {
  constexpr int kMajor[7] = {0, 2, 4, 5, 7, 9, 11}, kMinor[7] = {0, 2, 3, 5, 7, 8, 10};
  const int key = rng.range(0, 11);
  const int* steps = rng.uniform() < 0.5 ? kMajor : kMinor;
  const auto in_key = [&](int pitch) {
    return std::find(steps, steps + 7, (pitch - key + 120) % 12) != steps + 7;
  };
  std::vector<double> lengths = {0.5, 0.5, 0.5, 0.75, 1.0, 1.0, 1.5, 2.0};
  if (bpm <= 140) lengths.insert(lengths.end(), {0.25, 0.25});
  const std::vector<double> rests = {0.25, 0.5, 0.5, 1.0}, breaths = {0.5, 1.0, 2.0};
  std::vector<Event> events;
  int position = rng.range(1, 4), direction = 1, last_pitch = -1;
  for (int phrase = 0; phrase < phrases; ++phrase) {
    // One cell per pitch of the key in the box, on the lowest-pitched string that reaches it.
    std::vector<Placed> cells;
    for (int s = 6; s >= 1; --s)
      for (int f = 0; f <= position + 3; ++f) {
        if (f > 0 ? f < position - 1 : position > 2) continue;
        const int pitch = pitch_of(s, f);
        if (!in_key(pitch)) continue;
        if (std::none_of(cells.begin(), cells.end(),
                         [&](const Placed& c) { return pitch_of(c.string, c.fret) == pitch; }))
          cells.push_back(Placed{s, f, -1});
      }
    std::sort(cells.begin(), cells.end(), [](const Placed& a, const Placed& b) {
      return pitch_of(a.string, a.fret) < pitch_of(b.string, b.fret);
    });
    const int n = static_cast<int>(cells.size());
    // Start next to where the last phrase ended.
    int i = rng.range(0, n - 1);
    for (int c = 0; c < n && last_pitch >= 0; ++c)
      if (std::abs(pitch_of(cells[c].string, cells[c].fret) - last_pitch) <
          std::abs(pitch_of(cells[i].string, cells[i].fret) - last_pitch))
        i = c;
    const double length = 4.0 * rng.range(2, 4);
    for (double b = 0; b < length;) {
      const double d = std::min(rng.pick(lengths), length - b);
      events.push_back(Event{{cells[static_cast<std::size_t>(i)]}, d, 0});
      last_pitch = pitch_of(cells[i].string, cells[i].fret);
      b += d;
      if (b < length && rng.uniform() < 0.2) {
        const double r = std::min(rng.pick(rests), length - b);
        events.push_back(Event{{}, r, 0});
        b += r;
      }
      const int step = rng.uniform() < 0.75 ? rng.range(1, 2) : rng.range(3, 5);
      i += rng.uniform() < 0.5 ? step : -step;
      if (i < 0) i = -i;
      if (i >= n) i = 2 * (n - 1) - i;
      i = std::clamp(i, 0, n - 1);
    }
    if (rng.uniform() < 0.7) events.push_back(Event{{}, rng.pick(breaths), 0});
    int shift = rng.range(2, 7) * direction;
    if (position + shift < 1 || position + shift > kMaxFret - 3)
      direction = -direction, shift = -shift;
    position = std::clamp(position + shift, 1, kMaxFret - 3);
  }
  return events;
}

// Legato phrases (lead playing): hammer-ons, pull-offs, hammer-pull turns, trills and slides,
// between a few picked notes, in a hand position that moves with the slides and now and then on
// its own. The technique bits are those the tab readers set, on the note the legato starts from
// (ASCII tab "5h7", "7p5", "5/7"; Guitar Pro's slide flags): the fingering planner keeps one
// finger through a slide (both notes also name it) and the procedural performer keeps that
// finger pressed, sliding it to the target; the notes before a hammer-on or pull-off last until
// the next one sounds.
inline std::vector<Event> legato_phrases(Rng& rng, int figures) {
  std::vector<Event> events;
  int position = rng.range(2, kMaxFret - 3);
  const std::vector<double> fast = {0.25, 0.5}, picked = {0.5, 0.5, 1.0};
  for (int k = 0; k < figures; ++k) {
    const int s = rng.range(1, 6);
    const double d = rng.pick(fast);
    const auto play = [&](int fret, Technique t, double beats, int finger = -1) {
      events.push_back(Event{{Placed{s, fret, finger, t}}, beats, 0});
    };
    const int a = position + rng.range(0, 1), b = position + rng.range(2, 3);
    switch (rng.range(0, 4)) {
    case 0: // hammer-on
      play(a, Technique::hammer_on, d);
      play(b, Technique::none, 2 * d);
      break;
    case 1: // pull-off
      play(b, Technique::pull_off, d);
      play(a, Technique::none, 2 * d);
      break;
    case 2: // hammer-on and pull-off back
      play(a, Technique::hammer_on, d);
      play(b, Technique::pull_off, d);
      play(a, Technique::none, 2 * d);
      break;
    case 3: // trill
      for (int r = 0; r < 4; ++r)
        play(r % 2 ? b : a, r % 2 ? Technique::pull_off : Technique::hammer_on, 0.25);
      play(a, Technique::none, 2 * d);
      break;
    default: { // slide with the index or the ring finger, the hand moving with it
      const int finger = rng.uniform() < 0.5 ? 1 : 3;
      int to = position + rng.range(2, 5) * (rng.uniform() < 0.5 ? -1 : 1);
      if (to < 1 || to > kMaxFret - 3) to = 2 * position - to;
      to = std::clamp(to, 1, kMaxFret - 3);
      const Technique slide =
          rng.uniform() < 0.5 ? Technique::slide_legato : Technique::slide_shift;
      play(position + finger - 1, slide, 2 * d, finger);
      play(to + finger - 1, Technique::none, 2 * d, finger);
      position = to;
      break;
    }
    }
    // A few picked notes on this or a neighbouring string, sometimes a rest.
    for (int n = rng.range(1, 3); n > 0; --n)
      events.push_back(
          Event{{Placed{std::clamp(s + rng.range(-1, 1), 1, 6), position + rng.range(0, 3), -1}},
                rng.pick(picked),
                0});
    if (rng.uniform() < 0.25) events.push_back(Event{{}, rng.pick(picked), 0});
    if (rng.uniform() < 0.2)
      position =
          std::clamp(position + rng.range(1, 4) * (rng.uniform() < 0.5 ? -1 : 1), 1, kMaxFret - 3);
  }
  return events;
}

// Fingerpicking over a held chord: per bar a pattern of eighths, p the thumb on the chord's
// lowest string (q its second-lowest, for an alternating bass), i, m, a on its three highest;
// open and barre chords, the barre anywhere up the neck, 1-2 bars each. Every note rings until
// the chord changes, so the hand holds the shape (the "arpeggio" kind's other takes go up and
// down one chord).
inline std::vector<Event> picked_arpeggios(Rng& rng, int chords) {
  static const std::vector<std::string> patterns = {"pimapima", "pimamimi", "pamipami",
                                                    "pmqipmqi", "piqmpiqa", "pimaqima"};
  const auto& shapes = chord_shapes();
  std::vector<Event> events;
  for (int c = 0; c < chords; ++c) {
    const ChordShape& shape = shapes[static_cast<std::size_t>(rng.range(0, 11))];
    const std::vector<Placed> notes =
        fingered_chord(chord_notes(shape, shape.barre ? rng.range(1, kMaxFret - 2) : 0));
    const std::size_t n = notes.size(); // lowest string first, at least 4 notes
    const int bars = rng.range(1, 2);
    for (int bar = 0; bar < bars; ++bar) {
      const std::string& pattern = rng.pick(patterns);
      for (std::size_t k = 0; k < pattern.size(); ++k) {
        const char p = pattern[k];
        const std::size_t at = p == 'p'   ? 0
                               : p == 'q' ? 1
                               : p == 'i' ? n - 3
                               : p == 'm' ? n - 2
                                          : n - 1;
        const double left = 0.5 * static_cast<double>((bars - bar) * 8 - static_cast<int>(k));
        events.push_back(Event{{notes[at]}, 0.5, left});
      }
    }
  }
  return events;
}

enum class Split { train, validation, test };
inline const char* split_name(Split s) {
  switch (s) {
  case Split::train: return "train";
  case Split::validation: return "validation";
  default: return "test";
  }
}

struct TakeSpec {
  std::string name;    // unique in the repertoire; also the take's directory name
  std::string kind;    // scale, spider, random, two_note, finger_pairs, chords, arpeggio,
                       // strummed, melody, legato
  std::string content; // the unit of the split: kind + every parameter except tempo and seed
  Split split = Split::train;
  int key = -1; // scales: pitch class of the key (C = 0)
  double bpm = 120;
  std::uint64_t seed = 0; // seeds this take's randomness (content, noise, augmentation)
  Score score;
};

struct RepertoireOptions {
  double scale = 1.0; // multiplies the number of takes of each kind and their length
  std::uint64_t seed = 1;
};

// Scale keys by split (no Table 4 key in training; like the paper, one key each for validation
// (A) and test (Db); the six Table 4 keys are test material too, so no checkpoint is chosen on
// them).
inline Split scale_split(int key) {
  if (is_table4_key(key)) return Split::test;
  if (key == 9) return Split::validation; // A
  if (key == 1) return Split::test;       // Db
  return Split::train;                    // C, D, F, Ab
}

// Other kinds: variant v of a kind goes to train, validation, test in the paper's 10:2:2 ratio
// (v mod 7: 1 -> validation, 2 -> test, else train), so every split sees every kind.
inline Split variant_split(int v) {
  const int r = v % 7;
  return r == 1 ? Split::validation : r == 2 ? Split::test : Split::train;
}

// The whole repertoire. At scale 1: 24 scale takes (12 keys x 2 position sets), 7 takes of each
// other kind (chords and arpeggio: 7 more, the moving and the picked ones); tempos 60-200 BPM,
// the song kinds (strummed, melody, legato and those 14) 60-180. Every take, with its tempo
// variants and augmentations, lives in exactly one split.
inline std::vector<TakeSpec> build_repertoire(const RepertoireOptions& opt = {}) {
  if (!(opt.scale > 0 && opt.scale <= 100))
    throw std::invalid_argument("repertoire scale must be in (0, 100]");
  std::vector<TakeSpec> takes;
  Rng master(opt.seed);
  const auto tempo = [&](int lo, int hi) { return 5.0 * master.range(lo / 5, hi / 5); };
  const auto count = [&](int base) {
    return std::max(1, static_cast<int>(std::lround(base * opt.scale)));
  };
  // `content`: the take's events, or its Score where the generator needs more than events.
  const auto add = [&](TakeSpec t, const auto& content) {
    t.seed = derive_seed(opt.seed, takes.size());
    if constexpr (std::is_same_v<std::decay_t<decltype(content)>, Score>)
      t.score = content;
    else
      t.score = make_score(content, t.bpm);
    t.name += "_" + std::to_string(static_cast<int>(t.bpm)) + "bpm";
    for (const TakeSpec& o : takes)
      if (o.name == t.name) throw std::logic_error("repertoire: duplicate take " + t.name);
    takes.push_back(std::move(t));
  };

  // Scales: every key, two takes each, over several positions (up and down, eighth notes).
  for (int key = 0; key < 12; ++key) {
    for (int set = 0; set < 2; ++set) {
      TakeSpec t;
      t.kind = "scale";
      t.key = key;
      t.split = scale_split(key);
      t.bpm = tempo(60, 160);
      std::vector<Event> events;
      std::string positions;
      const int reps = count(2);
      // Set 0 climbs from the lowest two-octave position, set 1 uses one-octave positions
      // higher up the neck.
      const int octaves = set == 0 ? 2 : 1;
      int p = first_scale_position(key, octaves, set == 0 ? 1 : 5);
      for (int n = 0; n < 3 && p > 0; ++n) {
        const std::vector<Placed> seq = up_and_down(major_scale_in_position(key, p, octaves));
        for (int r = 0; r < reps; ++r) append_single_notes(events, seq, 0.5);
        positions += "p" + std::to_string(p);
        p = first_scale_position(key, octaves, p + 2);
      }
      t.name = std::string("scale_") + kKeyNames[key] + "_" + std::to_string(octaves) + "oct_" +
               positions;
      t.content = t.name;
      add(t, events);
    }
  }

  constexpr std::array<std::array<int, 4>, 7> kSpiderOrders = {{{0, 1, 2, 3},
                                                                {0, 2, 1, 3},
                                                                {0, 1, 3, 2},
                                                                {0, 3, 1, 2},
                                                                {0, 2, 3, 1},
                                                                {1, 0, 3, 2},
                                                                {0, 3, 2, 1}}};
  const int variants = std::max(3, count(7));
  // Random kinds: the content is variant v's own random stream (`stream` of its content seed),
  // so another seed gives new content and one seed's variants never share it.
  const auto random_take = [&](int v, const char* kind, const std::string& name,
                               std::uint64_t stream, int max_bpm, auto generate) {
    TakeSpec t;
    t.kind = kind;
    t.split = variant_split(v);
    t.bpm = tempo(60, max_bpm);
    t.name = name + "_v" + std::to_string(v);
    t.content = t.name;
    Rng rng(derive_seed(derive_seed(opt.seed ^ 0xC0FFEEull, static_cast<unsigned>(v)), stream));
    add(t, generate(rng, t.bpm));
  };
  for (int v = 0; v < variants; ++v) {
    const int vi = v % 7;
    const std::string tag = "v" + std::to_string(v);
    {
      TakeSpec t;
      t.kind = "spider";
      t.split = variant_split(v);
      t.bpm = tempo(60, 200);
      const auto& order = kSpiderOrders[static_cast<std::size_t>(vi)];
      const int start = 1 + (v / 7) % 4;
      std::string o;
      for (int k : order) o += std::to_string(k + 1);
      t.content = "spider_" + o + "_from" + std::to_string(start);
      t.name = t.content + "_" + tag;
      add(t, spider_exercise(order, start, std::max(1, count(4)), 0.5));
    }
    {
      TakeSpec t;
      t.kind = "finger_pairs";
      t.split = variant_split(v);
      t.bpm = tempo(60, 200);
      const int position = 1 + (vi * 2 + v / 7) % 11;
      const bool down = v % 2 == 0;
      t.content = "fingerpairs_p" + std::to_string(position) + (down ? "_down" : "_up");
      t.name = t.content + "_" + tag;
      std::vector<Event> events = finger_pair_exercise(position, 2, down, 0.5);
      // Repeat a few positions higher for longer takes.
      for (int r = 1; r < count(2); ++r) {
        const auto more = finger_pair_exercise(std::min(12, position + 2 * r), 2, down, 0.5);
        events.insert(events.end(), more.begin(), more.end());
      }
      add(t, events);
    }
    random_take(v, "random", "random", 0, 200,
                [&](Rng& r, double) { return random_notes(r, count(160)); });
    random_take(v, "two_note", "two_note", 1, 200,
                [&](Rng& r, double) { return two_note_chords(r, count(60)); });
    random_take(v, "chords", "chords", 2, 200,
                [&](Rng& r, double) { return chord_progression(r, count(30), v % 2 == 1); });
    random_take(v, "arpeggio", "arpeggio", 3, 200,
                [&](Rng& r, double) { return arpeggios(r, count(12)); });
  }
  // The kinds of songs, after the exercises above so that those keep their master draws, seeds
  // and content for a seed; tempos 60-180 BPM.
  for (int v = 0; v < variants; ++v) {
    random_take(v, "strummed", "strummed", 4, 180,
                [&](Rng& r, double bpm) { return strummed_progression(r, count(16), bpm); });
    random_take(v, "melody", "melody", 5, 180,
                [&](Rng& r, double bpm) { return melody_phrases(r, count(8), bpm); });
    random_take(v, "legato", "legato", 6, 180,
                [&](Rng& r, double) { return legato_phrases(r, count(32)); });
    random_take(v, "chords", "chords_moving", 7, 180,
                [&](Rng& r, double) { return moving_chords(r, count(30)); });
    random_take(v, "arpeggio", "arpeggio_picked", 8, 180,
                [&](Rng& r, double) { return picked_arpeggios(r, count(8)); });
  }
  return takes;
}

// ---- Augmentation (paper §5.1) on a (Score, motion) pair ----

struct MotionTake {
  Score score;
  double fps = 60;
  std::vector<Pose> poses; // frame k at time k / fps
};

// Pose between a and b: positions linearly, angles along the shorter way round.
inline Pose lerp_pose(const Pose& a, const Pose& b, double t) {
  Pose p;
  for (int i = 0; i < kPoseSize; ++i) {
    const double d =
        i < pose_index::wrist_rotation ? b[i] - a[i] : std::remainder(b[i] - a[i], 2 * kPi);
    p[i] = a[i] + t * d;
  }
  return p;
}

inline Pose sample_motion(const std::vector<Pose>& poses, double fps, double t) {
  const double x = std::clamp(t * fps, 0.0, static_cast<double>(poses.size() - 1));
  const auto k = static_cast<std::size_t>(std::floor(x));
  if (k + 1 >= poses.size()) return poses.back();
  return lerp_pose(poses[k], poses[k + 1], x - static_cast<double>(k));
}

// Clip reversal: the frames in reverse order, every note mirrored in time about the take's end.
inline MotionTake reverse_take(const MotionTake& in) {
  if (in.poses.empty() || !(in.fps > 0))
    throw std::invalid_argument("reverse_take: empty motion or non-positive fps");
  MotionTake out = in;
  std::reverse(out.poses.begin(), out.poses.end());
  const double end = static_cast<double>(in.poses.size() - 1) / in.fps;
  for (Note& n : out.score.notes) n.onset = std::max(0.0, end - (n.onset + n.duration));
  out.score.sort_notes();
  return out;
}

// The 20 evenly spaced speed factors between 0.1 (a tenth of the speed) and 2 (double speed).
inline std::array<double, 20> speed_factors() {
  std::array<double, 20> f{};
  for (int i = 0; i < 20; ++i) f[static_cast<std::size_t>(i)] = 0.1 + i * (2.0 - 0.1) / 19.0;
  return f;
}

// Piecewise-linear time warp, knots (old time, new time), both increasing.
struct TimeWarp {
  std::vector<double> from, to;
  static double map(const std::vector<double>& a, const std::vector<double>& b, double t) {
    if (t <= a.front()) return b.front() + (t - a.front());
    for (std::size_t i = 1; i < a.size(); ++i)
      if (t <= a[i]) return b[i - 1] + (t - a[i - 1]) * (b[i] - b[i - 1]) / (a[i] - a[i - 1]);
    return b.back() + (t - a.back()) * (b.back() - b[b.size() - 2]) / (a.back() - a[a.size() - 2]);
  }
  double forward(double t) const { return map(from, to, t); }
  double inverse(double t) const { return map(to, from, t); }
};

// Random speed scaling: consecutive note events (notes with one onset) are grouped, each group
// gets a factor drawn from speed_factors(); groups have 3-8 events for factors below 1 and 8-30
// above (factor 1: 3-8). A group spans from its first onset to the next group's first onset (the
// first from time 0, the last to the end of the motion); its notes and motion play `factor`
// times as fast. The motion is resampled at the same fps at the warped times, interpolating
// between frames (slower) or skipping frames (faster).
inline MotionTake speed_scale_take(const MotionTake& in, std::uint64_t seed) {
  if (in.poses.size() < 2) throw std::invalid_argument("speed_scale_take: motion too short");
  if (!(in.fps > 0)) throw std::invalid_argument("speed_scale_take: fps must be positive");
  Rng rng(seed);
  std::vector<double> onsets;
  for (const Note& n : in.score.notes)
    if (onsets.empty() || n.onset > onsets.back() + 1e-9) onsets.push_back(n.onset);
  const double end = static_cast<double>(in.poses.size() - 1) / in.fps;
  const auto factors = speed_factors();
  TimeWarp warp;
  warp.from = {0.0};
  warp.to = {0.0};
  // Each pass adds one group; `next` is the index of the next group's first event. Once the
  // events run out the group reaches the end of the motion, so the loop ends.
  std::size_t next = 0;
  while (warp.from.back() < end - 1e-9) {
    const double f = factors[static_cast<std::size_t>(rng.range(0, 19))];
    next += static_cast<std::size_t>(f > 1.0 + 1e-9 ? rng.range(8, 30) : rng.range(3, 8));
    const double stop = next < onsets.size() ? std::min(onsets[next], end) : end;
    if (stop <= warp.from.back() + 1e-9) continue;
    warp.to.push_back(warp.to.back() + (stop - warp.from.back()) / f);
    warp.from.push_back(stop);
  }
  MotionTake out;
  out.fps = in.fps;
  out.score = in.score;
  for (Note& n : out.score.notes) {
    const double a = warp.forward(n.onset), b = warp.forward(n.onset + n.duration);
    n.onset = a;
    n.duration = b - a;
  }
  const double new_end = warp.to.back();
  const std::size_t frames = frames_within(new_end, in.fps);
  out.poses.resize(frames);
  for (std::size_t k = 0; k < frames; ++k)
    out.poses[k] = sample_motion(in.poses, in.fps, warp.inverse(static_cast<double>(k) / in.fps));
  return out;
}

// Every frame k of a motion at `from_fps` resampled at `to_fps` (120 -> 60: every other frame).
inline std::vector<Pose> resample_motion(const std::vector<Pose>& poses, double from_fps,
                                         double to_fps) {
  if (!(from_fps > 0 && to_fps > 0))
    throw std::invalid_argument("resample_motion: frame rates must be positive");
  if (poses.empty()) return {};
  const double end = static_cast<double>(poses.size() - 1) / from_fps;
  const std::size_t frames = frames_within(end, to_fps);
  std::vector<Pose> out(frames);
  for (std::size_t k = 0; k < frames; ++k)
    out[k] = sample_motion(poses, from_fps, static_cast<double>(k) / to_fps);
  return out;
}

} // namespace repertoire
} // namespace frethand
