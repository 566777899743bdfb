// String assignment: a place on the neck (string, fret) for every note that has only a pitch
// (MIDI, MusicXML without a TAB staff), chosen together with the hand position and the fingers
// by the fingering planner's own cost model (fingering.hpp).
//
// Each track is planned on its own, cut into events as the planner cuts a score (the notes with
// one onset). A candidate of an event is a joint assignment: one (string, fret) per note within
// the tuning, the capo and the fret range, no two notes on one string, and a fingering the
// planner accepts for its pressed notes (so a chord is within the hand's reach exactly when the
// planner can finger it). Costs, weights in FingeringCosts and StringAssignmentCosts:
//   unary        the planner's candidate cost (stretch, weak fingers, barres), plus the hand's
//                height (per fret of hand position above the first), a chord's span beyond one
//                finger per fret, and the strings a chord leaves out between its outer strings
//   open string  per open string, more the higher the hand sits; an event of open strings only
//                leaves the hand where it is, so an open string is cheap where it saves a shift
//   transition   the planner's shift (less after a pause) and same-finger costs; strings a line
//                of single notes skips; a note that lands on a string still sounding another
//                note (it would cut it short); a held note the new hand position cannot reach; a
//                legato (hammer-on, pull-off, slide) whose next note (the first later note a
//                hammer-on can reach upwards, a pull-off downwards, a slide either way) is not on
//                its string, or whose string another note takes first
// Bends, vibrato, slides and pull-offs need a pressed string: they get an open one only where
// the pitch has no other place.
// A beam Viterbi keeps the best `beam` states per event (a state is a candidate with the hand
// position it leaves and the strings still sounding), so the time is linear in the number of
// events; events with the same pitches and marks share their candidates.
//
// Frets are written from the track's capo, as the score holds them (score.hpp): with the capo at
// fret c the frets below c are unavailable, fret 0 is the open string under the capo (no finger
// presses it) and fret f sounds, and is pressed, at fret c + f from the nut. Inside, places
// count from the nut (fret c is the capo's open string).
#pragma once

#include <frethand/plan/fingering.hpp>
#include <frethand/plan/score.hpp>

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace frethand {

struct StringAssignmentCosts {
  double fret_height = 0.5;           // per fret of hand position above the first
  double chord_span = 1.0;            // per fret a chord's pressed frets span beyond four frets
  double inner_string_gap = 1.0;      // per string a chord leaves out between its outer strings
  double open_string = 0.1;           // per open string
  double open_string_per_fret = 0.25; // per open string, per fret of hand position above the first
  double string_skip = 0.3;           // per string a line of single notes skips to its next note
  double cut_sounding = 2.5;          // a note on a string that still sounds another note
  double held_out_of_reach = 1.5;     // a sounding pressed note the new hand position cannot reach
  double legato_string_change = 6.0;  // a legato's next note is not on its string
  double pause = 0.5;                 // seconds between onsets after which a shift is easier:
  double shift_after_pause = 0.5;     // the planner's shift cost is scaled by this
};

struct StringAssignmentOptions {
  // MIDI per string, string 1 (highest) first. Empty: each track's own tuning
  // (tuning_of_track(), standard EADGBE where a file names none). Given: it becomes every
  // track's tuning, and notes whose tab was written for another tuning are placed again.
  std::vector<int> tuning;
  // The capo's fret. Empty: each track's own (Score::track_capos). Given: it becomes every placed
  // track's capo, and notes whose tab was written for another capo are placed again.
  std::optional<int> capo;
  int max_fret = 24;
  bool reassign_all = false; // also place the notes that have a tab (from their pitch)
  std::size_t beam = 32;     // states kept per event
  FingeringCosts fingering;
  StringAssignmentCosts costs;
};

// A note the assignment removed from the score, and why.
struct DroppedNote {
  Note note;
  std::string reason;
};

struct StringAssignmentReport {
  std::size_t placed = 0;          // notes given a string and fret
  std::size_t fingers_cleared = 0; // the file's fingers that do not fit where notes were placed
  std::vector<DroppedNote> dropped;
};

namespace detail {

inline constexpr int kMaxEventNotes = 8;
// The widest fret span of pressed notes the planner can finger (index stretched back, little
// finger stretched up); wider joint assignments are not enumerated.
inline constexpr int kMaxPressedSpan = 3 + 2 * kFingerReach;
inline constexpr std::size_t kMaxAssignmentsPerEvent = 24; // cheapest joint assignments kept
inline constexpr std::size_t kMaxFingeringsPerAssignment = 6;
inline constexpr std::size_t kMaxEnumeratedAssignments = 4096;
inline constexpr std::size_t kMaxSearchSteps = 32768;

// Legato marks that ask for the next note on the same string: +1 a hammer-on (the next note is
// higher), -1 a pull-off (lower), 2 a slide (either way); 0 none.
inline int legato_direction(const Note& n) {
  if (has(n.techniques, Technique::hammer_on)) return 1;
  if (has(n.techniques, Technique::pull_off)) return -1;
  if (has(n.techniques, Technique::slide_shift) || has(n.techniques, Technique::slide_legato))
    return 2;
  return 0;
}

// Whether `pitch` can be the next note of a legato from `from` (legato_direction()): a hammer-on
// or pull-off within the hand's four frets and their stretch, a slide within an octave; the same
// pitch too, as files mark legato to a repeated note.
inline bool continues_legato(int from, int direction, int pitch) {
  constexpr int kHandReach = 3 + 2 * kFingerReach;
  if (direction == 1) return pitch >= from && pitch <= from + kHandReach;
  if (direction == -1) return pitch <= from && pitch >= from - kHandReach;
  return std::abs(pitch - from) <= 12;
}

// Marks that only a pressed string can play: a bend, vibrato, a slide, a pull-off from the note.
inline bool needs_pressed_string(const Note& n) {
  constexpr Technique pressed[] = {
      Technique::bend,           Technique::vibrato,        Technique::pull_off,
      Technique::slide_shift,    Technique::slide_legato,   Technique::slide_in_below,
      Technique::slide_in_above, Technique::slide_out_down, Technique::slide_out_up};
  return std::any_of(std::begin(pressed), std::end(pressed),
                     [&](Technique t) { return has(n.techniques, t); });
}

// A note of an event as the assignment sees it: free (placed from its pitch) or fixed (its tab
// stays), in a canonical slot order so that equal events share their candidates.
struct SlotNote {
  int note = 0; // index into Score::notes
  int pitch = -1;
  int string = 0, fret = 0; // fixed notes only
  int annotated = -1;
  bool pressable = true;      // neither dead nor tapped: a fretted place needs the hand
  bool needs_pressed = false; // no open string (needs_pressed_string)
  bool slides_out = false;
  int legato = 0; // legato_direction()
  std::vector<int> key() const {
    return {pitch, string, fret, annotated, pressable, needs_pressed, slides_out, legato};
  }
};

struct Placement {
  int string = 0, fret = 0;
};

// One joint candidate of an event: a place per slot, the planner's fingering of the pressed
// ones (EventNote::note is the slot), position 0 when nothing is pressed (the hand stays).
struct PlacedCandidate {
  std::array<Placement, kMaxEventNotes> place{};
  FingeredEvent pressed;
  FingeringCandidate fingering;
  double cost = 0;
  int open_strings = 0;
  std::uint32_t strings = 0; // bit s - 1 per string it plays
  bool fingers_kept = true;  // the file's fingers fit; else the planner ignored them
};

struct EventOptions {
  std::vector<int> pitches; // per slot
  std::vector<int> legato;  // per slot: legato_direction()
  std::vector<PlacedCandidate> candidates;
  std::vector<int> dropped_slots;
  std::string drop_reason;
};

struct TrackTuning {
  const std::vector<int>* open; // MIDI per string
  int capo, max_fret;
};

inline bool presses(const SlotNote& n, int fret, int capo) { return n.pressable && fret > capo; }

// The places of one slot into `out` (kMaxEventNotes at most), how many: every string whose fret
// range holds the pitch (fixed: its own); a note that needs a pressed string gets an open one
// only where no pressed place exists.
inline int places_of(const SlotNote& n, const TrackTuning& t, Placement* out) {
  if (n.string > 0) {
    out[0] = Placement{n.string, n.fret};
    return 1;
  }
  const int strings = std::min(static_cast<int>(t.open->size()), kMaxEventNotes);
  int count = 0;
  for (int lowest : {n.needs_pressed ? t.capo + 1 : t.capo, t.capo}) {
    for (int s = 1; s <= strings; ++s) {
      const int fret = n.pitch - (*t.open)[static_cast<std::size_t>(s - 1)];
      if (fret >= lowest && fret <= t.max_fret) out[count++] = Placement{s, fret};
    }
    if (count > 0) break;
  }
  return count;
}

// Calls found(place, rank) for the joint assignments of slots[0..k) (k <= kMaxEventNotes), depth
// first: distinct strings, pressed frets within kMaxPressedSpan; rank is the pressed span plus
// the hand's height. Bounded by kMaxSearchSteps and kMaxEnumeratedAssignments; no allocation.
template <class Found>
void for_each_assignment(const SlotNote* slots, int k, const TrackTuning& t, double fret_height,
                         Found&& found) {
  std::array<std::array<Placement, kMaxEventNotes>, kMaxEventNotes> places{};
  std::array<int, kMaxEventNotes> counts{};
  for (int i = 0; i < k; ++i) counts[i] = places_of(slots[i], t, places[i].data());
  std::array<Placement, kMaxEventNotes> current{};
  std::size_t steps = 0, emitted = 0;
  const auto search = [&](auto&& self, int i, std::uint32_t used, int low, int high) -> void {
    if (++steps > kMaxSearchSteps || emitted >= kMaxEnumeratedAssignments) return;
    if (i == k) {
      const int span = high >= low ? high - low : 0;
      const int position = high >= low ? low : 0;
      ++emitted;
      found(static_cast<const std::array<Placement, kMaxEventNotes>&>(current),
            span + fret_height * position);
      return;
    }
    for (int c = 0; c < counts[i]; ++c) {
      const Placement& p = places[i][c];
      const std::uint32_t bit = 1u << (p.string - 1);
      if (used & bit) continue;
      int lo = low, hi = high;
      if (presses(slots[i], p.fret, t.capo)) {
        lo = std::min(lo, p.fret);
        hi = std::max(hi, p.fret);
        if (hi - lo > kMaxPressedSpan) continue;
      }
      current[i] = p;
      self(self, i + 1, used | bit, lo, hi);
    }
  };
  search(search, 0, 0u, std::numeric_limits<int>::max(), std::numeric_limits<int>::min());
}

// Strings between the lowest and the highest bit of `strings` that are not in it.
inline int inner_gaps(std::uint32_t strings) {
  if (!strings) return 0;
  int low = 0, high = 31;
  while (!((strings >> low) & 1u)) ++low;
  while (!((strings >> high) & 1u)) --high;
  int gaps = 0;
  for (int b = low; b <= high; ++b) gaps += !((strings >> b) & 1u);
  return gaps;
}

// The string of a one-string mask, 0 for none or several.
inline int only_string(std::uint32_t strings) {
  if (!strings || (strings & (strings - 1))) return 0;
  int s = 1;
  while (!(strings & 1u)) strings >>= 1, ++s;
  return s;
}

// An assignment as a candidate without its fingering: the pressed notes (EventNote::note is the
// slot, `end` 0), the strings it plays, its open strings, and in `cost` the chord's shape
// (pressed frets beyond one finger per fret, strings left out inside it). Reuses out's storage.
inline void describe_assignment(const SlotNote* slots, int k,
                                const std::array<Placement, kMaxEventNotes>& place,
                                const TrackTuning& t, const StringAssignmentCosts& w,
                                bool keep_annotations, PlacedCandidate& out) {
  out.place = place;
  out.pressed.notes.clear();
  out.strings = 0;
  out.open_strings = 0;
  out.fingers_kept = keep_annotations;
  for (int i = 0; i < k; ++i) {
    const Placement& p = place[static_cast<std::size_t>(i)];
    out.strings |= 1u << (p.string - 1);
    if (presses(slots[i], p.fret, t.capo)) {
      out.pressed.notes.push_back(EventNote{
          i, p.string, p.fret, keep_annotations ? slots[i].annotated : -1, slots[i].slides_out});
    } else if (slots[i].pressable) {
      ++out.open_strings;
    }
  }
  int low = std::numeric_limits<int>::max(), high = 0;
  for (const EventNote& e : out.pressed.notes)
    low = std::min(low, e.fret), high = std::max(high, e.fret);
  out.cost = out.pressed.notes.empty() ? 0.0 : w.chord_span * std::max(0, high - low - 3);
  out.cost += w.inner_string_gap * inner_gaps(out.strings);
}

// The unary cost of an assignment (describe_assignment) fingered by `f`: the planner's cost, the
// hand's height and the chord's shape.
inline double placed_cost(const PlacedCandidate& assignment, const FingeringCandidate& f,
                          const StringAssignmentCosts& w) {
  return f.cost + w.fret_height * (f.position - 1) + assignment.cost;
}

// Joint candidates of the slots, each assignment with its cheapest fingerings; empty when no
// assignment is in reach.
inline std::vector<PlacedCandidate> place_event(const std::vector<SlotNote>& slots,
                                                const TrackTuning& t,
                                                const StringAssignmentOptions& o,
                                                bool keep_annotations) {
  const int k = static_cast<int>(slots.size());
  struct Assignment {
    std::array<Placement, kMaxEventNotes> place;
    double rank;
  };
  std::vector<Assignment> found;
  for_each_assignment(slots.data(), k, t, o.costs.fret_height,
                      [&](const std::array<Placement, kMaxEventNotes>& place, double rank) {
                        found.push_back(Assignment{place, rank});
                      });
  std::sort(found.begin(), found.end(),
            [](const Assignment& a, const Assignment& b) { return a.rank < b.rank; });
  if (found.size() > kMaxAssignmentsPerEvent) found.resize(kMaxAssignmentsPerEvent);

  std::vector<PlacedCandidate> out;
  for (const Assignment& a : found) {
    PlacedCandidate base;
    describe_assignment(slots.data(), k, a.place, t, o.costs, keep_annotations, base);
    if (base.pressed.notes.empty()) {
      out.push_back(base); // nothing to press: the hand stays where it is
      continue;
    }
    std::vector<FingeringCandidate> fingerings = candidates(base.pressed, o.fingering);
    std::sort(
        fingerings.begin(), fingerings.end(),
        [](const FingeringCandidate& x, const FingeringCandidate& y) { return x.cost < y.cost; });
    if (fingerings.size() > kMaxFingeringsPerAssignment)
      fingerings.resize(kMaxFingeringsPerAssignment);
    for (const FingeringCandidate& f : fingerings) {
      PlacedCandidate c = base;
      c.fingering = f;
      c.cost = placed_cost(base, f, o.costs);
      out.push_back(std::move(c));
    }
  }
  return out;
}

// Candidates of the slots, with and else without the file's fingers.
inline std::vector<PlacedCandidate> place_slots(const std::vector<SlotNote>& slots,
                                                const TrackTuning& t,
                                                const StringAssignmentOptions& o) {
  if (slots.size() > static_cast<std::size_t>(kMaxEventNotes)) return {};
  std::vector<PlacedCandidate> out = place_event(slots, t, o, true);
  if (out.empty()) out = place_event(slots, t, o, false);
  return out;
}

// Candidates of an event; where none is in reach, free notes are dropped until some are, one at
// a time: the first whose removal makes the rest placeable, in the order inner voices (highest
// first), the lowest, the highest. Fixed notes are never dropped: an event of fixed notes the
// planner cannot finger is played as written, pressing nothing here (the planner reports it).
inline EventOptions event_options(std::vector<SlotNote> slots, const TrackTuning& t,
                                  const StringAssignmentOptions& o) {
  EventOptions out;
  for (const SlotNote& slot : slots) {
    out.pitches.push_back(slot.pitch);
    out.legato.push_back(slot.legato);
  }
  const std::size_t written = slots.size();
  std::vector<int> slot_index(slots.size());
  for (std::size_t i = 0; i < slots.size(); ++i) slot_index[i] = static_cast<int>(i);
  const auto is_free = [](const SlotNote& s) { return s.string == 0; };
  out.candidates = place_slots(slots, t, o);
  while (out.candidates.empty() && std::any_of(slots.begin(), slots.end(), is_free)) {
    // Slots are in ascending pitch: the inner ones are 1..size-2.
    const int n = static_cast<int>(slots.size());
    std::vector<int> order;
    for (int i = n - 2; i >= 1; --i) order.push_back(i);
    order.push_back(0);
    if (n > 1) order.push_back(n - 1);
    int drop = -1;
    for (int i : order) {
      if (!is_free(slots[static_cast<std::size_t>(i)])) continue;
      if (drop < 0) drop = i; // none works alone: drop the first and go on
      std::vector<SlotNote> rest = slots;
      rest.erase(rest.begin() + i);
      out.candidates = place_slots(rest, t, o);
      if (!out.candidates.empty()) {
        drop = i;
        break;
      }
    }
    out.dropped_slots.push_back(slot_index[static_cast<std::size_t>(drop)]);
    slots.erase(slots.begin() + drop);
    slot_index.erase(slot_index.begin() + drop);
    out.drop_reason = "its chord of " + std::to_string(written) +
                      " notes has no place on the strings within the hand's reach";
  }
  if (out.candidates.empty() && !slots.empty()) {
    PlacedCandidate as_written;
    for (std::size_t i = 0; i < slots.size(); ++i) {
      as_written.place[i] = Placement{slots[i].string, slots[i].fret};
      as_written.strings |= 1u << (slots[i].string - 1);
    }
    out.candidates.push_back(as_written);
  }
  // The candidates' slots index the kept slots; give them the event's slot numbers.
  for (PlacedCandidate& c : out.candidates) {
    std::array<Placement, kMaxEventNotes> place{};
    for (std::size_t i = 0; i < slot_index.size(); ++i) place[slot_index[i]] = c.place[i];
    c.place = place;
    for (EventNote& e : c.pressed.notes) e.note = slot_index[e.note];
  }
  return out;
}

// What a string holds after an event: the note that sounds, and the legato it starts.
struct Sounding {
  double until = -1;
  int fret = 0;         // > 0: pressed
  int legato_from = -1; // the pitch of a legato waiting for its next note
  int legato_direction = 0;
};

struct BeamState {
  int candidate = -1; // in its event's candidates; -1: before the first event
  int from = -1;      // in the previous layer
  int position = 0;   // hand position after the event; 0: not placed yet
  double cost = 0;
  std::array<Sounding, kMaxEventNotes> sounding{};
};

struct AssignEvent {
  double onset = 0;
  std::vector<int> notes; // Score note per slot
  std::vector<bool> free; // per slot: placed here (else its tab stays)
  const EventOptions* options = nullptr;
};

// What an event does to the legato a string is waiting on: its next note lands on the string
// (continues), lands elsewhere or another note takes the string first (broken), or neither
// (waits).
enum class LegatoStep { waits, continues, broken };

inline LegatoStep legato_step(const Sounding& held, int string, const int* pitches,
                              std::size_t slots, const PlacedCandidate& c) {
  if (held.legato_from < 0) return LegatoStep::waits;
  bool next_here = false, next_elsewhere = false, other_here = false;
  for (std::size_t i = 0; i < slots; ++i) {
    const int placed = c.place[i].string;
    if (placed <= 0) continue; // a dropped slot
    if (continues_legato(held.legato_from, held.legato_direction, pitches[i]))
      (placed == string ? next_here : next_elsewhere) = true;
    else if (placed == string)
      other_here = true;
  }
  if (next_here) return LegatoStep::continues;
  return next_elsewhere || other_here ? LegatoStep::broken : LegatoStep::waits;
}

// The hand position after candidate c fingered by `f`, from `from`: an event that presses
// nothing leaves the hand where it is.
inline int hand_after(int from, const PlacedCandidate& c, const FingeringCandidate& f) {
  return f.position > 0 && !c.pressed.notes.empty() ? f.position : from;
}

// What `open` open strings cost with the hand at `position`: more the higher it sits.
inline double open_string_cost(int open, int position, const StringAssignmentCosts& w) {
  return open * (w.open_string + w.open_string_per_fret * std::max(0, position - 1));
}

// A step's costs from the previous event (`before` fingered by `before_fingering`; null for the
// first) and the hand at `from` (0: not placed yet) to candidate c fingered by `f` with the hand
// at `position`: the shift (less after a pause of `gap` seconds), the same-finger costs, the open
// strings by the hand position, the strings a line of single notes skips.
inline double placement_step_cost(int from, int position, const PlacedCandidate* before,
                                  const FingeringCandidate* before_fingering,
                                  const PlacedCandidate& c, const FingeringCandidate& f, double gap,
                                  const StringAssignmentOptions& o) {
  const StringAssignmentCosts& w = o.costs;
  double cost = 0;
  if (from > 0)
    cost += shift_cost(from, position, o.fingering) * (gap >= w.pause ? w.shift_after_pause : 1.0);
  if (!c.pressed.notes.empty() && before && !before->pressed.notes.empty())
    cost += finger_change_cost(before->pressed, *before_fingering, c.pressed, f, o.fingering);
  cost += open_string_cost(c.open_strings, position, w);
  if (before) {
    const int a = only_string(before->strings), b = only_string(c.strings);
    if (a > 0 && b > 0) cost += w.string_skip * std::max(0, std::abs(a - b) - 1);
  }
  return cost;
}

// What the strings still sounding at `onset` (and the legatos waiting on them) make candidate c,
// with the hand at `position`, cost: a cut note, a broken legato, a held note out of reach.
inline double sounding_cost(const std::array<Sounding, kMaxEventNotes>& sounding,
                            const int* pitches, std::size_t slots, const PlacedCandidate& c,
                            int position, double onset, const StringAssignmentCosts& w) {
  double cost = 0;
  for (int string = 1; string <= kMaxEventNotes; ++string) {
    const Sounding& held = sounding[static_cast<std::size_t>(string - 1)];
    const LegatoStep legato = legato_step(held, string, pitches, slots, c);
    if (legato == LegatoStep::broken) cost += w.legato_string_change;
    if (held.until <= onset + kSameOnset) continue;
    if (c.strings & (1u << (string - 1))) {
      if (legato != LegatoStep::continues) cost += w.cut_sounding;
    } else if (held.fret > 0 && position > 0 && !hand_reaches(position, held.fret)) {
      cost += w.held_out_of_reach;
    }
  }
  return cost;
}

// What the strings hold after candidate c of an event whose slot i has pitch pitches[i], legato
// direction legato[i] and ends at end_of(i).
template <class EndOf>
void leave_sounding(std::array<Sounding, kMaxEventNotes>& sounding, const PlacedCandidate& c,
                    const int* pitches, const int* legato, std::size_t slots, int capo,
                    EndOf&& end_of) {
  for (int string = 1; string <= kMaxEventNotes; ++string) {
    Sounding& held = sounding[static_cast<std::size_t>(string - 1)];
    if (legato_step(held, string, pitches, slots, c) != LegatoStep::waits) held.legato_from = -1;
  }
  for (std::size_t i = 0; i < slots; ++i) {
    const Placement& p = c.place[i];
    if (p.string <= 0) continue; // a dropped slot
    sounding[static_cast<std::size_t>(p.string - 1)] =
        Sounding{end_of(i), p.fret > capo ? p.fret : 0, legato[i] ? pitches[i] : -1, legato[i]};
  }
}

inline double step_cost(const BeamState& s, const PlacedCandidate* before, const PlacedCandidate& c,
                        const EventOptions& ev, double onset, double gap,
                        const StringAssignmentOptions& o) {
  const int position = hand_after(s.position, c, c.fingering);
  return c.cost +
         placement_step_cost(s.position, position, before, before ? &before->fingering : nullptr, c,
                             c.fingering, gap, o) +
         sounding_cost(s.sounding, ev.pitches.data(), ev.pitches.size(), c, position, onset,
                       o.costs);
}

// The beam Viterbi over one track's events; returns the chosen candidate per event.
inline std::vector<int> beam_viterbi(const Score& score, const std::vector<AssignEvent>& events,
                                     const TrackTuning& t, const StringAssignmentOptions& o) {
  const std::size_t beam = std::max<std::size_t>(o.beam, 1);
  std::vector<BeamState> layer(1), next;
  // history[e]: (candidate, from) of the states kept after event e.
  std::vector<std::vector<std::pair<int, int>>> history(events.size());
  const int positions = t.max_fret + 2;
  std::vector<int> slot_of_key;
  for (std::size_t e = 0; e < events.size(); ++e) {
    const AssignEvent& ev = events[e];
    const std::vector<PlacedCandidate>& cands = ev.options->candidates;
    const std::vector<PlacedCandidate>* before =
        e > 0 ? &events[e - 1].options->candidates : nullptr;
    // One state per (candidate, hand position): candidates that press nothing keep the
    // position they inherit.
    slot_of_key.assign(cands.size() * static_cast<std::size_t>(positions), -1);
    next.clear();
    for (std::size_t si = 0; si < layer.size(); ++si) {
      const BeamState& s = layer[si];
      const PlacedCandidate* prev =
          before && s.candidate >= 0 ? &(*before)[static_cast<std::size_t>(s.candidate)] : nullptr;
      for (std::size_t j = 0; j < cands.size(); ++j) {
        const PlacedCandidate& c = cands[j];
        const double cost = s.cost + step_cost(s, prev, c, *ev.options, ev.onset,
                                               e > 0 ? ev.onset - events[e - 1].onset : 0.0, o);
        const int position = c.pressed.notes.empty() ? s.position : c.fingering.position;
        const std::size_t key =
            j * static_cast<std::size_t>(positions) + static_cast<std::size_t>(position);
        int& slot = slot_of_key[key];
        if (slot >= 0 && next[static_cast<std::size_t>(slot)].cost <= cost) continue;
        BeamState n;
        n.candidate = static_cast<int>(j);
        n.from = static_cast<int>(si);
        n.position = position;
        n.cost = cost;
        if (slot < 0) {
          slot = static_cast<int>(next.size());
          next.push_back(n);
        } else {
          next[static_cast<std::size_t>(slot)] = n;
        }
      }
    }
    if (next.size() > beam) {
      std::nth_element(next.begin(), next.begin() + static_cast<std::ptrdiff_t>(beam), next.end(),
                       [](const BeamState& a, const BeamState& b) { return a.cost < b.cost; });
      next.resize(beam);
    }
    // What the kept states leave sounding.
    history[e].reserve(next.size());
    for (BeamState& n : next) {
      const BeamState& s = layer[static_cast<std::size_t>(n.from)];
      const PlacedCandidate& c = cands[static_cast<std::size_t>(n.candidate)];
      n.sounding = s.sounding;
      leave_sounding(n.sounding, c, ev.options->pitches.data(), ev.options->legato.data(),
                     ev.notes.size(), t.capo, [&](std::size_t i) {
                       const Note& note = score.notes[static_cast<std::size_t>(ev.notes[i])];
                       return note.onset + note.duration;
                     });
      history[e].emplace_back(n.candidate, n.from);
    }
    std::swap(layer, next);
  }
  std::vector<int> choice(events.size(), 0);
  if (events.empty()) return choice;
  std::size_t best = 0;
  for (std::size_t i = 1; i < layer.size(); ++i)
    if (layer[i].cost < layer[best].cost) best = i;
  int state = static_cast<int>(best);
  for (std::size_t e = events.size(); e-- > 0;) {
    const auto& [candidate, from] = history[e][static_cast<std::size_t>(state)];
    choice[e] = candidate;
    state = from;
  }
  return choice;
}

} // namespace detail

// Places the notes that need it (see StringAssignmentOptions) and removes those it cannot place,
// listing them in the report; the score's notes stay sorted by (onset, string). Throws
// std::invalid_argument for a tuning of no or more than 8 strings or a capo (given, or a track's)
// outside 0..max_fret - 1. Sets each placed track's Score::track_capos.
inline StringAssignmentReport assign_strings(Score& score,
                                             const StringAssignmentOptions& options = {}) {
  using namespace detail;
  if (options.tuning.size() > static_cast<std::size_t>(kMaxEventNotes) ||
      std::any_of(options.tuning.begin(), options.tuning.end(),
                  [](int p) { return p < 0 || p > 127; }))
    throw std::invalid_argument("assign_strings: the tuning needs 1..8 strings of MIDI 0..127");
  if (options.max_fret < 1 || options.max_fret > 36 ||
      (options.capo && (*options.capo < 0 || *options.capo >= options.max_fret)))
    throw std::invalid_argument("assign_strings: max_fret must be 1..36 and the capo below it");
  StringAssignmentOptions o = options;
  o.fingering.max_fret = std::max(o.fingering.max_fret, o.max_fret);
  StringAssignmentReport report;
  std::vector<int> tracks;
  for (const Note& n : score.notes)
    if (std::find(tracks.begin(), tracks.end(), n.track) == tracks.end()) tracks.push_back(n.track);
  // Pitches before any tuning changes: a tab's pitch is its old tuning's.
  for (Note& n : score.notes)
    if (n.pitch < 0) n.pitch = tab_pitch(score, n);
  std::vector<std::vector<int>> old_tunings;
  std::vector<int> old_capos;
  for (int track : tracks) {
    old_tunings.push_back(tuning_of_track(score, track));
    old_capos.push_back(capo_of_track(score, track));
  }
  if (!o.tuning.empty()) {
    score.tuning = o.tuning;
    for (std::vector<int>& t : score.track_tunings) t = o.tuning;
  }

  std::vector<bool> drop(score.notes.size(), false);
  const auto drop_note = [&](int i, std::string reason) {
    drop[static_cast<std::size_t>(i)] = true;
    report.dropped.push_back(
        DroppedNote{score.notes[static_cast<std::size_t>(i)], std::move(reason)});
  };
  for (std::size_t ti = 0; ti < tracks.size(); ++ti) {
    const int track = tracks[ti];
    const std::vector<int>& open = tuning_of_track(score, track);
    if (open.empty() || open.size() > static_cast<std::size_t>(kMaxEventNotes))
      throw std::invalid_argument("assign_strings: track " + std::to_string(track) + " has " +
                                  std::to_string(open.size()) + " strings (1..8 are placed)");
    const int capo = o.capo.value_or(old_capos[ti]);
    if (capo >= o.max_fret)
      throw std::invalid_argument("assign_strings: track " + std::to_string(track) +
                                  " has its capo at fret " + std::to_string(capo) +
                                  ", not below max_fret");
    const TrackTuning tt{&open, capo, o.max_fret};
    const bool retuned = open != old_tunings[ti] || capo != old_capos[ti];
    if (track >= 0) {
      if (static_cast<std::size_t>(track) >= score.track_capos.size())
        score.track_capos.resize(static_cast<std::size_t>(track) + 1, 0);
      score.track_capos[static_cast<std::size_t>(track)] = capo;
    }
    int lowest = std::numeric_limits<int>::max(), highest = std::numeric_limits<int>::min();
    for (int p : open) lowest = std::min(lowest, p + tt.capo), highest = std::max(highest, p);
    highest += tt.max_fret;

    // The track's notes in onset order, cut into events; each slot free or fixed.
    std::vector<int> order;
    for (int i = 0; i < static_cast<int>(score.notes.size()); ++i)
      if (score.notes[static_cast<std::size_t>(i)].track == track) order.push_back(i);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
      return score.notes[static_cast<std::size_t>(a)].onset <
             score.notes[static_cast<std::size_t>(b)].onset;
    });
    std::vector<std::vector<SlotNote>> event_slots;
    std::vector<double> onsets;
    bool any_free = false;
    for (int i : order) {
      const Note& n = score.notes[static_cast<std::size_t>(i)];
      // A dead note or a harmonic is no pitch to place: it keeps the tab it has.
      const bool pitched =
          !has(n.techniques, Technique::dead_note) && !has(n.techniques, Technique::harmonic);
      const bool on_neck = n.has_tab() && n.string <= static_cast<int>(open.size());
      const bool tab_fits =
          on_neck && (!pitched || (n.fret >= 0 && n.fret + tt.capo <= tt.max_fret));
      const bool place = !n.has_tab() || (pitched && (o.reassign_all || retuned || !tab_fits));
      SlotNote slot;
      slot.note = i;
      slot.pitch = n.pitch;
      slot.annotated = n.finger ? *n.finger : -1;
      slot.pressable =
          !has(n.techniques, Technique::dead_note) && !has(n.techniques, Technique::tapped);
      slot.slides_out =
          has(n.techniques, Technique::slide_shift) || has(n.techniques, Technique::slide_legato);
      slot.legato = legato_direction(n);
      slot.needs_pressed = needs_pressed_string(n);
      if (place) {
        if (n.pitch < 0) {
          drop_note(i, "it has neither a pitch nor a string and fret");
          continue;
        }
        if (n.pitch < lowest || n.pitch > highest) {
          drop_note(i, "pitch " + pitch_name(n.pitch) + " (" + std::to_string(n.pitch) +
                           ") is outside the tuning's range " + pitch_name(lowest) + ".." +
                           pitch_name(highest));
          continue;
        }
        any_free = true;
      } else if (!tab_fits) {
        drop_note(i, "its string " + std::to_string(n.string) + " fret " + std::to_string(n.fret) +
                         " is not on the neck");
        continue;
      } else {
        slot.string = n.string;
        slot.fret = n.fret + tt.capo; // from the nut, the capo's open string at the capo
      }
      if (onsets.empty() || n.onset - onsets.back() > kSameOnset) {
        onsets.push_back(n.onset);
        event_slots.emplace_back();
      }
      event_slots.back().push_back(slot);
    }
    if (!any_free) continue;

    std::map<std::vector<int>, EventOptions> cache;
    std::vector<AssignEvent> events;
    for (std::size_t e = 0; e < event_slots.size(); ++e) {
      std::vector<SlotNote>& slots = event_slots[e];
      std::stable_sort(slots.begin(), slots.end(),
                       [](const SlotNote& a, const SlotNote& b) { return a.pitch < b.pitch; });
      std::vector<int> key;
      for (const SlotNote& s : slots) {
        const std::vector<int> k = s.key();
        key.insert(key.end(), k.begin(), k.end());
      }
      auto it = cache.find(key);
      if (it == cache.end()) it = cache.emplace(key, event_options(slots, tt, o)).first;
      AssignEvent ev;
      ev.onset = onsets[e];
      ev.options = &it->second;
      for (const SlotNote& s : slots) {
        ev.notes.push_back(s.note);
        ev.free.push_back(s.string == 0);
      }
      for (int slot : it->second.dropped_slots)
        drop_note(ev.notes[static_cast<std::size_t>(slot)], it->second.drop_reason);
      if (!it->second.candidates.empty()) events.push_back(std::move(ev));
    }
    const std::vector<int> choice = beam_viterbi(score, events, tt, o);
    for (std::size_t e = 0; e < events.size(); ++e) {
      const PlacedCandidate& c = events[e].options->candidates[static_cast<std::size_t>(choice[e])];
      for (std::size_t i = 0; i < events[e].notes.size(); ++i) {
        if (c.place[i].string <= 0) continue; // dropped
        Note& n = score.notes[static_cast<std::size_t>(events[e].notes[i])];
        n.string = c.place[i].string;
        n.fret = c.place[i].fret - tt.capo;
        report.placed += events[e].free[i];
        if (!c.fingers_kept && n.finger) {
          n.finger.reset();
          ++report.fingers_cleared;
        }
      }
    }
  }
  std::vector<Note> kept;
  kept.reserve(score.notes.size());
  for (std::size_t i = 0; i < score.notes.size(); ++i)
    if (!drop[i]) kept.push_back(std::move(score.notes[i]));
  score.notes = std::move(kept);
  score.sort_notes();
  return report;
}

} // namespace frethand
