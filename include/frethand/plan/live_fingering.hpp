// Live fingering: the planner of fingering.hpp for notes that arrive one at a time.
//
// plan_fingering's Viterbi runs forward as the notes arrive, over the same events (the notes
// within kSameOnset of one onset: a chord may arrive note by note), candidates, shift and
// finger-change costs, so its forward values are the whole piece's up to the newest note. A
// window of pending events keeps its back-pointers: each pending note's finger and hand position
// is the one on the best path to the newest event, read again after every note, so a later note
// can still change it. commit() makes the oldest pending event final (fixed-lag decoding) and
// applies plan_fingering's held-finger repair; the caller commits an event when it needs its
// notes, and add() commits the oldest itself when the window is full. Where the best paths have
// merged within the pending events, the decisions are plan_fingering's.
//
// Bounded work, fixed storage: an event keeps at most `candidates` candidates, the cheapest by
// the unary cost, in enumeration order (an 8-note chord at one fret has thousands, which
// plan_fingering keeps), so a note costs one enumeration of its event's fingerings and
// candidates^2 transitions; a note out of onset order recomputes the pending columns from its
// event on. Every array is sized at construction: nothing allocates after it, nothing throws.
// A note older than the final events cannot join the plan: it gets the cheapest fingering of its
// own, at once and final.
//
// Pitch-only notes (Note::has_tab() false, a pitch: MIDI, a keyboard) get their string and fret
// here too, chosen with the finger and the hand position: an event with one is placed as
// string_assignment.hpp places it, its candidates every joint (string, fret) within the tuning,
// the capo and the fret range (the cheapest assignments first, as assign_strings keeps them),
// each fingered by the planner, at assign_strings' unary and step costs. Unlike its beam, the DP
// is first order: a step sees the strings the event before leaves sounding, not older ones. An
// event that presses nothing keeps one candidate per hand position, so the hand stays (a move
// costs a shift). Where a chord has no place within reach, its highest pitch goes unplaced until
// the rest has one.
#pragma once

#include <frethand/core/frames.hpp>
#include <frethand/core/tuning.hpp>
#include <frethand/plan/fingering.hpp>
#include <frethand/plan/string_assignment.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

namespace frethand {

struct LiveFingeringOptions {
  std::size_t window = 32;     // pending events at most (>= 1)
  std::size_t candidates = 64; // candidates kept per event (>= 1)
  FingeringCosts costs;
  // Where pitch-only notes may go: the open strings' MIDI pitches, string 1 first (empty:
  // standard tuning; at most kMaxFingeredNotes strings), and a capo (the frets below it are
  // unavailable; its open strings are fret 0, as the hand plays them); string assignment's costs
  // beside the planner's.
  std::vector<int> tuning;
  int capo = 0;
  StringAssignmentCosts placement;
};

// A note's finger (1..4, 0 thumb, -1 none: an open string, or a note of its event no hand can
// reach with the rest), hand position and place (string, fret: a tabbed note's own, a pitch-only
// note's chosen one, from the nut as the hand presses it, 0 for an open string under the capo
// too (fret_from_nut); 0, 0 for a note left without a place), for the id the caller gave it.
// `onset` is its event's.
struct LiveDecision {
  int id = 0;
  double onset = 0;
  int finger = -1;
  int position = 0;
  int string = 0;
  int fret = 0;
};

class LiveFingering {
public:
  explicit LiveFingering(const LiveFingeringOptions& options = {})
      : opt_(options), window_(std::max<std::size_t>(options.window, 1)),
        kept_(std::max<std::size_t>(options.candidates, 1)) {
    placing_.tuning = options.tuning.empty()
                          ? std::vector<int>(kStandardTuning.begin(), kStandardTuning.end())
                          : options.tuning;
    if (placing_.tuning.size() > kMaxFingeredNotes) placing_.tuning.resize(kMaxFingeredNotes);
    capo_ = std::clamp(options.capo, 0, std::max(0, options.costs.max_fret - 1));
    placing_.capo = capo_;
    placing_.max_fret = options.costs.max_fret;
    placing_.fingering = options.costs;
    placing_.costs = options.placement;
    const std::size_t slots = window_ + 2; // pending, the last final event, a late note
    columns_.resize(slots);
    for (Column& c : columns_) {
      for (FingeredEvent* e : {&c.arrived, &c.event}) {
        e->notes.reserve(kMaxFingeredNotes);
        e->finger.reserve(kMaxFingeredNotes);
        e->unplayable.reserve(kMaxArrivals);
      }
    }
    candidate_.resize(slots * kept_);
    placement_of_.resize(slots * kept_);
    value_.resize(slots * kept_);
    from_.resize(slots * kept_);
    ranked_.resize(kept_);
    placements_.resize(slots * kMaxPlacements);
    for (detail::PlacedCandidate& p : placements_) p.pressed.notes.reserve(kMaxFingeredNotes);
    assignments_.resize(kMaxPlacements);
    order_.resize(slots);
    held_.reserve(kMaxFingeredNotes);
    reset();
  }

  // Forgets every note.
  void reset() {
    for (std::size_t s = 0; s < order_.size(); ++s) order_[s] = s;
    used_ = 0;
    has_final_ = false;
    held_.clear();
  }

  std::size_t pending() const { return used_ - has_final_; }
  // The onset of the oldest pending event (pending() > 0).
  double oldest_onset() const { return column(has_final_).arrived.onset; }

  // Adds a fretting goal (Note::is_fretting_goal, string 1..8) or a pitch-only note (no tab,
  // pitch 0..127, neither dead nor tapped), with finite times, named `id`; false for anything
  // else. `on_final(const LiveDecision&)` receives the notes this makes final: the oldest event
  // when the window was full, or the note itself when it is late (at or before the last final
  // event), above the highest fret, a pitch no string reaches, or one note too many at its onset.
  template <class OnFinal> bool add(const Note& n, int id, OnFinal&& on_final) {
    const bool pitch_only = !n.has_tab() && n.pitch >= 0 && n.pitch <= 127 &&
                            !has(n.techniques, Technique::dead_note) &&
                            !has(n.techniques, Technique::tapped);
    if (!(pitch_only ||
          (n.is_fretting_goal() && n.string <= static_cast<int>(kMaxFingeredNotes))) ||
        !std::isfinite(n.onset) || !std::isfinite(n.duration))
      return false;
    const detail::SlotNote slot = pitch_only ? pitched_slot(n, id) : detail::SlotNote{};
    std::array<detail::Placement, kMaxFingeredNotes> places{};
    if (pitch_only ? detail::places_of(slot, tuning(), places.data()) == 0
                   : n.fret > opt_.costs.max_fret) { // no place, or no hand position reaches it
      on_final(
          LiveDecision{id, n.onset, -1, 0, pitch_only ? 0 : n.string, pitch_only ? 0 : n.fret});
      return true;
    }
    // The newest event at or before the note (within kSameOnset), if any.
    std::size_t at = used_;
    while (at > 0 && column(at - 1).arrived.onset - kSameOnset > n.onset) --at;
    const bool joins = at > 0 && n.onset - column(at - 1).arrived.onset <= kSameOnset;
    if (joins ? at - 1 < has_final_ : at == 0 && has_final_) {
      Column& col = column(order_.size() - 1); // never in use
      start_column(col, n.onset);
      arrive(col, n, id, slot);
      late(order_.size() - 1, on_final);
      return true;
    }
    if (joins) {
      Column& col = column(at - 1);
      if (col.arrived.notes.size() + col.arrived.unplayable.size() + col.pitched_count >=
          kMaxArrivals) {
        on_final(LiveDecision{id, col.arrived.onset, -1, 0, 0, 0});
        return true;
      }
      arrive(col, n, id, slot);
      update_from(at - 1);
      return true;
    }
    if (pending() == window_) { // make room; the note may then be late
      commit(on_final);
      return add(n, id, on_final);
    }
    std::rotate(order_.begin() + static_cast<std::ptrdiff_t>(at),
                order_.begin() + static_cast<std::ptrdiff_t>(used_),
                order_.begin() + static_cast<std::ptrdiff_t>(used_) + 1);
    ++used_;
    start_column(column(at), n.onset);
    arrive(column(at), n, id, slot);
    update_from(at);
    return true;
  }

  // Makes the oldest pending event final (pending() > 0) and passes each of its notes to
  // `on_final`.
  template <class OnFinal> void commit(OnFinal&& on_final) {
    if (pending() == 0) return;
    const std::size_t c = has_final_;
    const std::size_t j = path_choice(c);
    const FingeringCandidate& chosen = candidates_of(c)[j];
    const detail::PlacedCandidate& placed = placement(c, j);
    Column& col = column(c);
    FingeredEvent& e = col.event;
    if (col.placing) e.notes.assign(placed.pressed.notes.begin(), placed.pressed.notes.end());
    e.position = chosen.position;
    e.finger.assign(chosen.finger.begin(),
                    chosen.finger.begin() + static_cast<std::ptrdiff_t>(e.notes.size()));
    detail::keep_held_fingers(e, held_, opt_.costs);
    decide(col, placed, e.finger.data(), chosen.position, on_final);
    if (has_final_) { // the committed event becomes the one the next pending event follows
      std::rotate(order_.begin(), order_.begin() + 1,
                  order_.begin() + static_cast<std::ptrdiff_t>(used_));
      --used_;
    }
    has_final_ = true;
  }

  // Makes final every pending event whose first frame at `fps` (frames.hpp) is before `frame`.
  template <class OnFinal>
  void commit_before_frame(std::size_t frame, double fps, OnFinal&& on_final) {
    while (pending() > 0 && first_frame_at(oldest_onset(), fps) < frame) commit(on_final);
  }

  // Passes the current decision for every pending note to `f(const LiveDecision&)`, oldest
  // event first; later notes may still change them.
  template <class F> void for_each_pending(F&& f) const {
    if (pending() == 0) return;
    std::size_t j = best_last();
    for (std::size_t c = used_; c-- > has_final_;) {
      const FingeringCandidate& chosen = candidates_of(c)[j];
      decide(column(c), placement(c, j), chosen.finger.data(), chosen.position, f);
      j = static_cast<std::size_t>(from_of(c)[j]);
    }
  }

private:
  // Notes one onset may bring (beyond its strings they are doubled notes, none of which sounds).
  static constexpr std::size_t kMaxArrivals = 2 * kMaxFingeredNotes;
  // Joint string assignments kept per event with pitch-only notes, as assign_strings keeps them.
  static constexpr std::size_t kMaxPlacements = detail::kMaxAssignmentsPerEvent;
  using Places = std::array<detail::Placement, kMaxFingeredNotes>;

  // One event of the DP. Its tabbed notes as they arrived (grouped by add_event_note) and as its
  // candidates finger them (make_feasible), its pitch-only notes (ascending pitch), and the slots
  // its placements index: the fingered tabbed notes, then the pitch-only ones placed. `placing`:
  // the candidates place pitch-only notes (string assignment's costs); else they finger the
  // tabbed notes alone (the planner's), with one placement, the notes as written.
  struct Column {
    FingeredEvent arrived, event;
    std::array<detail::SlotNote, kMaxFingeredNotes> pitched{};
    std::array<double, kMaxFingeredNotes> pitched_end{};
    std::size_t pitched_count = 0;
    std::array<detail::SlotNote, kMaxFingeredNotes> slot{};
    std::array<int, kMaxFingeredNotes> pitch{}, legato{};
    std::array<double, kMaxFingeredNotes> end{};
    std::size_t slots = 0, placements = 0, count = 0;
    bool placing = false;
  };
  // A candidate with its place in the enumeration, for keeping the cheapest in that order; `key`
  // is its cost with the open strings it plays at its hand position.
  struct Ranked {
    FingeringCandidate candidate;
    std::size_t index;
    double key;
    int placement;
    bool operator<(const Ranked& o) const {
      return key < o.key || (key == o.key && index < o.index);
    }
  };
  struct Assignment {
    Places place;
    double rank;
    std::size_t index;
    bool operator<(const Assignment& o) const {
      return rank < o.rank || (rank == o.rank && index < o.index);
    }
  };

  // Column c of the DP: c = 0 is the last final event when has_final_, then the pending ones.
  Column& column(std::size_t c) { return columns_[order_[c]]; }
  const Column& column(std::size_t c) const { return columns_[order_[c]]; }
  FingeringCandidate* candidates_of(std::size_t c) { return &candidate_[order_[c] * kept_]; }
  const FingeringCandidate* candidates_of(std::size_t c) const {
    return &candidate_[order_[c] * kept_];
  }
  double* values_of(std::size_t c) { return &value_[order_[c] * kept_]; }
  const double* values_of(std::size_t c) const { return &value_[order_[c] * kept_]; }
  const int* from_of(std::size_t c) const { return &from_[order_[c] * kept_]; }
  // The placement candidate j of column c plays.
  const detail::PlacedCandidate& placement(std::size_t c, std::size_t j) const {
    return placements_[order_[c] * kMaxPlacements +
                       static_cast<std::size_t>(placement_of_[order_[c] * kept_ + j])];
  }
  detail::TrackTuning tuning() const {
    return detail::TrackTuning{&placing_.tuning, capo_, placing_.max_fret};
  }

  static detail::SlotNote pitched_slot(const Note& n, int id) {
    detail::SlotNote s;
    s.note = id;
    s.pitch = n.pitch;
    s.annotated = n.finger ? *n.finger : -1;
    s.needs_pressed = detail::needs_pressed_string(n);
    s.slides_out =
        has(n.techniques, Technique::slide_shift) || has(n.techniques, Technique::slide_legato);
    s.legato = detail::legato_direction(n);
    return s;
  }
  static void start_column(Column& col, double onset) {
    col.arrived.onset = onset;
    col.arrived.notes.clear();
    col.arrived.unplayable.clear();
    col.pitched_count = 0;
  }
  // A note joins its event: tabbed as the planner groups them, pitch-only by pitch.
  static void arrive(Column& col, const Note& n, int id, const detail::SlotNote& slot) {
    if (n.has_tab()) {
      detail::add_event_note(col.arrived, detail::event_note(n, id));
      return;
    }
    if (col.pitched_count == kMaxFingeredNotes) {
      col.arrived.unplayable.push_back(id);
      return;
    }
    std::size_t i = col.pitched_count++;
    for (; i > 0 && col.pitched[i - 1].pitch > slot.pitch; --i) {
      col.pitched[i] = col.pitched[i - 1];
      col.pitched_end[i] = col.pitched_end[i - 1];
    }
    col.pitched[i] = slot;
    col.pitched_end[i] = n.onset + n.duration;
  }

  // Keeps r if it is among the cheapest kept_ so far (a heap of ranked_[0..count)).
  void rank(const Ranked& r, std::size_t& count) {
    const auto heap_end = [&] { return ranked_.begin() + static_cast<std::ptrdiff_t>(count); };
    if (count < kept_) {
      ranked_[count++] = r;
      std::push_heap(ranked_.begin(), heap_end());
    } else if (r < ranked_.front()) {
      std::pop_heap(ranked_.begin(), heap_end());
      ranked_[count - 1] = r;
      std::push_heap(ranked_.begin(), heap_end());
    }
  }
  // The kept candidates into `slot`, in enumeration order; how many.
  std::size_t store(std::size_t count, std::size_t slot) {
    std::sort(ranked_.begin(), ranked_.begin() + static_cast<std::ptrdiff_t>(count),
              [](const Ranked& a, const Ranked& b) { return a.index < b.index; });
    for (std::size_t j = 0; j < count; ++j) {
      candidate_[slot * kept_ + j] = ranked_[j].candidate;
      placement_of_[slot * kept_ + j] = ranked_[j].placement;
    }
    return count;
  }

  // The cheapest `kept_` fingerings of tabbed event e into slot `slot`; how many.
  std::size_t enumerate(const FingeredEvent& e, std::size_t slot) {
    std::size_t count = 0, index = 0;
    detail::for_each_candidate(e, opt_.costs, [&](const FingeringCandidate& f) {
      rank(Ranked{f, index, f.cost, 0}, count);
      ++index;
    });
    return store(count, slot);
  }

  // The cheapest `kept_` candidates of column `col`'s slots into slot `slot`: its cheapest
  // joint assignments, each fingered by the planner (one candidate per hand position where it
  // presses nothing); how many.
  std::size_t enumerate_placed(Column& col, std::size_t slot) {
    std::size_t assignments = 0, found = 0;
    detail::for_each_assignment(col.slot.data(), static_cast<int>(col.slots), tuning(),
                                placing_.costs.fret_height, [&](const Places& place, double rank) {
                                  const Assignment a{place, rank, found++};
                                  const auto heap_end = assignments_.begin() +
                                                        static_cast<std::ptrdiff_t>(assignments);
                                  if (assignments < kMaxPlacements) {
                                    assignments_[assignments++] = a;
                                    std::push_heap(assignments_.begin(), heap_end + 1);
                                  } else if (a < assignments_.front()) {
                                    std::pop_heap(assignments_.begin(), heap_end);
                                    assignments_[assignments - 1] = a;
                                    std::push_heap(assignments_.begin(), heap_end);
                                  }
                                });
    std::sort_heap(assignments_.begin(),
                   assignments_.begin() + static_cast<std::ptrdiff_t>(assignments));
    col.placements = assignments;
    std::size_t count = 0, index = 0;
    const StringAssignmentCosts& w = placing_.costs;
    for (std::size_t a = 0; a < assignments; ++a) {
      detail::PlacedCandidate& p = placements_[slot * kMaxPlacements + a];
      detail::describe_assignment(col.slot.data(), static_cast<int>(col.slots),
                                  assignments_[a].place, tuning(), w, true, p);
      for (EventNote& e : p.pressed.notes) e.end = col.end[static_cast<std::size_t>(e.note)];
      const int placed = static_cast<int>(a);
      if (p.pressed.notes.empty()) { // the hand stays where it is: every position
        for (int position = 1; position <= opt_.costs.max_fret; ++position) {
          FingeringCandidate f;
          f.position = position;
          f.cost = p.cost;
          rank(Ranked{f, index++, f.cost + detail::open_string_cost(p.open_strings, position, w),
                      placed},
               count);
        }
        continue;
      }
      detail::for_each_candidate(p.pressed, opt_.costs, [&](const FingeringCandidate& f) {
        FingeringCandidate g = f;
        g.cost = detail::placed_cost(p, f, w);
        rank(Ranked{g, index++, g.cost + detail::open_string_cost(p.open_strings, f.position, w),
                    placed},
             count);
      });
    }
    return store(count, slot);
  }

  // The slots of column c: its fingered tabbed notes, then its first `pitched` pitch-only notes
  // (at most kMaxFingeredNotes in all).
  void fill_slots(Column& col, std::size_t pitched) {
    col.slots = 0;
    for (const EventNote& e : col.event.notes) {
      detail::SlotNote s;
      s.note = e.note;
      s.string = e.string;
      s.fret = e.fret;
      s.annotated = e.annotated;
      s.slides_out = e.slides_out;
      const std::size_t string = static_cast<std::size_t>(e.string - 1);
      s.pitch = string < placing_.tuning.size() ? placing_.tuning[string] + e.fret : -1;
      col.end[col.slots] = e.end;
      col.slot[col.slots++] = s;
    }
    for (std::size_t i = 0; i < pitched; ++i) {
      col.end[col.slots] = col.pitched_end[i];
      col.slot[col.slots++] = col.pitched[i];
    }
    for (std::size_t i = 0; i < col.slots; ++i) {
      col.pitch[i] = col.slot[i].pitch;
      col.legato[i] = col.slot[i].legato;
    }
  }

  // The candidates of column c from its arrived notes. Tabbed notes alone: make_feasible drops
  // what no hand spans. With pitch-only notes: placed with the tabbed ones, the highest pitch
  // left out while no assignment is in reach.
  void refresh_candidates(std::size_t c) {
    Column& col = column(c);
    const std::size_t slot = order_[c];
    col.event.onset = col.arrived.onset;
    col.event.notes.assign(col.arrived.notes.begin(), col.arrived.notes.end());
    col.event.unplayable.assign(col.arrived.unplayable.begin(), col.arrived.unplayable.end());
    std::size_t pitched = std::min(col.pitched_count, kMaxFingeredNotes - col.event.notes.size());
    col.placing = true;
    for (;; --pitched) {
      if (pitched == 0 && !col.event.notes.empty()) {
        col.placing = false;
        break;
      }
      fill_slots(col, pitched);
      col.count = enumerate_placed(col, slot);
      if (col.count > 0 || pitched == 0) break;
    }
    for (std::size_t i = pitched; i < col.pitched_count; ++i)
      col.event.unplayable.push_back(col.pitched[i].note);
    if (col.placing) return;
    detail::make_feasible(col.event,
                          [&](const FingeredEvent& e) { return col.count = enumerate(e, slot); });
    // The notes as written: the one placement the candidates share.
    fill_slots(col, 0);
    col.placements = 1;
    detail::PlacedCandidate& p = placements_[slot * kMaxPlacements];
    p.pressed.notes.assign(col.event.notes.begin(), col.event.notes.end());
    p.strings = 0;
    p.open_strings = 0;
    p.cost = 0;
    for (std::size_t i = 0; i < col.slots; ++i) {
      p.place[i] = detail::Placement{col.slot[i].string, col.slot[i].fret};
      p.strings |= 1u << (col.slot[i].string - 1);
      p.pressed.notes[i].note = static_cast<int>(i);
    }
  }

  // What candidate j of column c costs on its own; for the first column of a placing event with
  // the open strings it plays.
  double unary(std::size_t c, std::size_t j) const {
    const FingeringCandidate& f = candidates_of(c)[j];
    if (!column(c).placing) return f.cost;
    return f.cost + detail::placement_step_cost(0, f.position, nullptr, nullptr, placement(c, j), f,
                                                0.0, placing_);
  }

  // Forward values of column c from column c - 1, as plan_fingering's viterbi sums them (for a
  // placing column, with assign_strings' step costs).
  void forward(std::size_t c) {
    const Column& cur = column(c);
    const FingeringCandidate* cand = candidates_of(c);
    double* value = values_of(c);
    int* from = &from_[order_[c] * kept_];
    if (c == 0) {
      for (std::size_t j = 0; j < cur.count; ++j) value[j] = unary(c, j), from[j] = -1;
      return;
    }
    const Column& prev = column(c - 1);
    const FingeringCandidate* before = candidates_of(c - 1);
    const double* before_value = values_of(c - 1);
    const int* before_placement = &placement_of_[order_[c - 1] * kept_];
    if (cur.placing) // what the event before leaves sounding, per placement of it
      for (std::size_t a = 0; a < prev.placements; ++a) {
        sounding_[a] = {};
        detail::leave_sounding(sounding_[a], placements_[order_[c - 1] * kMaxPlacements + a],
                               prev.pitch.data(), prev.legato.data(), prev.slots, capo_,
                               [&](std::size_t i) { return prev.end[i]; });
      }
    const double gap = cur.arrived.onset - prev.arrived.onset;
    for (std::size_t j = 0; j < cur.count; ++j) {
      const detail::PlacedCandidate& placed = placement(c, j);
      if (cur.placing)
        for (std::size_t a = 0; a < prev.placements; ++a)
          sounding_cost_[a] =
              detail::sounding_cost(sounding_[a], cur.pitch.data(), cur.slots, placed,
                                    cand[j].position, cur.arrived.onset, placing_.costs);
      from[j] = -1;
      value[j] = std::numeric_limits<double>::infinity();
      for (std::size_t i = 0; i < prev.count; ++i) {
        const detail::PlacedCandidate& before_placed = placement(c - 1, i);
        const double step =
            cur.placing
                ? detail::placement_step_cost(before[i].position, cand[j].position, &before_placed,
                                              &before[i], placed, cand[j], gap, placing_) +
                      sounding_cost_[static_cast<std::size_t>(before_placement[i])]
                : detail::transition_cost(before_placed.pressed, before[i], placed.pressed, cand[j],
                                          opt_.costs);
        const double v = before_value[i] + step + cand[j].cost;
        if (v < value[j]) value[j] = v, from[j] = static_cast<int>(i);
      }
    }
  }

  // Column c has new notes: its candidates, then the forward values from it to the newest.
  void update_from(std::size_t c) {
    refresh_candidates(c);
    for (std::size_t k = c; k < used_; ++k) forward(k);
  }

  // The cheapest candidate of the newest column (the first of equals, as plan_fingering).
  std::size_t best_last() const {
    const double* v = values_of(used_ - 1);
    return static_cast<std::size_t>(std::min_element(v, v + column(used_ - 1).count) - v);
  }
  // The candidate of column c on the best path to the newest column.
  std::size_t path_choice(std::size_t c) const {
    std::size_t j = best_last();
    for (std::size_t k = used_ - 1; k > c; --k) j = static_cast<std::size_t>(from_of(k)[j]);
    return j;
  }

  // The decisions for column col's notes: candidate `placed` with `finger` per pressed note; a
  // pitch-only note's place, from the nut with the capo's open string at the capo, as the hand
  // presses it.
  template <class F>
  void decide(const Column& col, const detail::PlacedCandidate& placed, const int* finger,
              int position, F&& f) const {
    for (std::size_t s = 0; s < col.slots; ++s) {
      int fingered = -1;
      for (std::size_t x = 0; x < placed.pressed.notes.size(); ++x)
        if (placed.pressed.notes[x].note == static_cast<int>(s)) fingered = finger[x];
      const detail::Placement& at = placed.place[s];
      const int fret = col.slot[s].string > 0 ? at.fret : fret_from_nut(at.fret - capo_, capo_);
      f(LiveDecision{col.slot[s].note, col.arrived.onset, fingered, position, at.string, fret});
    }
    for (int id : col.event.unplayable) f(LiveDecision{id, col.arrived.onset, -1, 0, 0, 0});
  }

  // A note too late to join the plan, alone in column c (never in use): the cheapest candidate
  // of its own.
  template <class OnFinal> void late(std::size_t c, OnFinal&& on_final) {
    refresh_candidates(c);
    std::size_t best = 0;
    for (std::size_t j = 1; j < column(c).count; ++j)
      if (unary(c, j) < unary(c, best)) best = j;
    const FingeringCandidate& f = candidates_of(c)[best];
    decide(column(c), placement(c, best), f.finger.data(), f.position, on_final);
  }

  LiveFingeringOptions opt_;
  StringAssignmentOptions placing_; // tuning, capo, fret range and costs of pitch-only notes
  int capo_ = 0;                    // placing_'s capo
  std::size_t window_, kept_;
  std::vector<Column> columns_;                     // per slot
  std::vector<FingeringCandidate> candidate_;       // per slot, kept_ each
  std::vector<int> placement_of_;                   // the placement of each candidate in its slot
  std::vector<detail::PlacedCandidate> placements_; // per slot, kMaxPlacements each
  std::vector<double> value_;                       // forward value per candidate
  std::vector<int> from_;                           // its best predecessor in the column before
  std::vector<Ranked> ranked_;                      // the cheapest candidates' heap
  std::vector<Assignment> assignments_;             // the cheapest assignments' heap
  std::array<std::array<detail::Sounding, kMaxFingeredNotes>, kMaxPlacements> sounding_{};
  std::array<double, kMaxPlacements> sounding_cost_{};
  std::vector<std::size_t> order_;     // slot of each column; used_ .. end free, the
                                       // last one the late note's
  std::size_t used_ = 0;               // columns in use
  bool has_final_ = false;             // column 0 is the last final event
  std::vector<detail::HeldNote> held_; // keep_held_fingers over the final events
};

} // namespace frethand
