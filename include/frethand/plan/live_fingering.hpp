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
#pragma once

#include <frethand/core/frames.hpp>
#include <frethand/plan/fingering.hpp>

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
};

// A note's finger (1..4, 0 thumb, -1 none: a note of its event no hand can reach with the rest)
// and hand position (0 with no finger), for the id the caller gave it. `onset` is its event's.
struct LiveDecision {
  int id = 0;
  double onset = 0;
  int finger = -1;
  int position = 0;
};

class LiveFingering {
public:
  explicit LiveFingering(const LiveFingeringOptions& options = {})
      : opt_(options), window_(std::max<std::size_t>(options.window, 1)),
        kept_(std::max<std::size_t>(options.candidates, 1)) {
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
    value_.resize(slots * kept_);
    from_.resize(slots * kept_);
    ranked_.resize(kept_);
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

  // Adds a fretting goal (Note::is_fretting_goal, string 1..8, finite times) named `id`; false
  // for anything else. `on_final(const LiveDecision&)` receives the notes this makes final: the
  // oldest event when the window was full, or the note itself when it is late (at or before the
  // last final event), above the highest fret or one note too many at its onset.
  template <class OnFinal> bool add(const Note& n, int id, OnFinal&& on_final) {
    if (!n.is_fretting_goal() || n.string > static_cast<int>(kMaxFingeredNotes) ||
        !std::isfinite(n.onset) || !std::isfinite(n.duration))
      return false;
    if (n.fret > opt_.costs.max_fret) { // no hand position reaches it
      on_final(LiveDecision{id, n.onset, -1, 0});
      return true;
    }
    const EventNote note = detail::event_note(n, id);
    // The newest event at or before the note (within kSameOnset), if any.
    std::size_t at = used_;
    while (at > 0 && column(at - 1).arrived.onset - kSameOnset > n.onset) --at;
    const bool joins = at > 0 && n.onset - column(at - 1).arrived.onset <= kSameOnset;
    if (joins ? at - 1 < has_final_ : at == 0 && has_final_) {
      late(note, n.onset, on_final);
      return true;
    }
    if (joins) {
      FingeredEvent& e = column(at - 1).arrived;
      if (e.notes.size() + e.unplayable.size() >= kMaxArrivals) {
        on_final(LiveDecision{id, e.onset, -1, 0});
        return true;
      }
      detail::add_event_note(e, note);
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
    FingeredEvent& e = column(at).arrived;
    e.onset = n.onset;
    e.notes.clear();
    e.unplayable.clear();
    detail::add_event_note(e, note);
    update_from(at);
    return true;
  }

  // Makes the oldest pending event final (pending() > 0) and passes each of its notes to
  // `on_final`.
  template <class OnFinal> void commit(OnFinal&& on_final) {
    if (pending() == 0) return;
    const std::size_t c = has_final_;
    const FingeringCandidate& chosen = candidates_of(c)[path_choice(c)];
    FingeredEvent& e = column(c).event;
    e.position = chosen.position;
    e.finger.assign(chosen.finger.begin(),
                    chosen.finger.begin() + static_cast<std::ptrdiff_t>(e.notes.size()));
    detail::keep_held_fingers(e, held_, opt_.costs);
    for (std::size_t i = 0; i < e.notes.size(); ++i)
      on_final(LiveDecision{e.notes[i].note, e.onset, e.finger[i], chosen.position});
    for (int id : e.unplayable) on_final(LiveDecision{id, e.onset, -1, 0});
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
      const FingeredEvent& e = column(c).event;
      for (std::size_t i = 0; i < e.notes.size(); ++i)
        f(LiveDecision{e.notes[i].note, e.onset, chosen.finger[i], chosen.position});
      for (int id : e.unplayable) f(LiveDecision{id, e.onset, -1, 0});
      j = static_cast<std::size_t>(from_of(c)[j]);
    }
  }

private:
  // Notes one onset may bring (beyond its strings they are doubled notes, none of which sounds).
  static constexpr std::size_t kMaxArrivals = 2 * kMaxFingeredNotes;

  // One event of the DP: its notes as they arrived (grouped by add_event_note), the notes its
  // candidates finger (make_feasible), and how many candidates it keeps.
  struct Column {
    FingeredEvent arrived, event;
    std::size_t count = 0;
  };
  // A candidate with its place in the enumeration, for keeping the cheapest in that order.
  struct Ranked {
    FingeringCandidate candidate;
    std::size_t index;
    bool operator<(const Ranked& o) const {
      return candidate.cost < o.candidate.cost ||
             (candidate.cost == o.candidate.cost && index < o.index);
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

  // The cheapest `kept_` candidates of e into slot `slot`, in enumeration order; how many.
  std::size_t enumerate(const FingeredEvent& e, std::size_t slot) {
    std::size_t count = 0, index = 0;
    detail::for_each_candidate(e, opt_.costs, [&](const FingeringCandidate& f) {
      const Ranked r{f, index++};
      if (count < kept_) {
        ranked_[count++] = r;
        std::push_heap(ranked_.begin(), ranked_.begin() + static_cast<std::ptrdiff_t>(count));
      } else if (r < ranked_.front()) {
        std::pop_heap(ranked_.begin(), ranked_.begin() + static_cast<std::ptrdiff_t>(count));
        ranked_[count - 1] = r;
        std::push_heap(ranked_.begin(), ranked_.begin() + static_cast<std::ptrdiff_t>(count));
      }
    });
    std::sort(ranked_.begin(), ranked_.begin() + static_cast<std::ptrdiff_t>(count),
              [](const Ranked& a, const Ranked& b) { return a.index < b.index; });
    for (std::size_t j = 0; j < count; ++j) candidate_[slot * kept_ + j] = ranked_[j].candidate;
    return count;
  }

  // The candidates of column c from its arrived notes (make_feasible drops what no hand spans).
  void refresh_candidates(std::size_t c) {
    Column& col = column(c);
    col.event.onset = col.arrived.onset;
    col.event.notes.assign(col.arrived.notes.begin(), col.arrived.notes.end());
    col.event.unplayable.assign(col.arrived.unplayable.begin(), col.arrived.unplayable.end());
    detail::make_feasible(
        col.event, [&](const FingeredEvent& e) { return col.count = enumerate(e, order_[c]); });
  }

  // Forward values of column c from column c - 1, as plan_fingering's viterbi sums them.
  void forward(std::size_t c) {
    const Column& cur = column(c);
    const FingeringCandidate* cand = candidates_of(c);
    double* value = values_of(c);
    int* from = &from_[order_[c] * kept_];
    for (std::size_t j = 0; j < cur.count; ++j) {
      from[j] = -1;
      if (c == 0) {
        value[j] = cand[j].cost;
        continue;
      }
      const Column& prev = column(c - 1);
      const FingeringCandidate* before = candidates_of(c - 1);
      const double* before_value = values_of(c - 1);
      value[j] = std::numeric_limits<double>::infinity();
      for (std::size_t i = 0; i < prev.count; ++i) {
        const double v =
            before_value[i] +
            detail::transition_cost(prev.event, before[i], cur.event, cand[j], opt_.costs) +
            cand[j].cost;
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

  // A note too late to join the plan: the cheapest fingering of its own.
  template <class OnFinal> void late(const EventNote& note, double onset, OnFinal&& on_final) {
    const std::size_t c = order_.size() - 1; // never in use
    Column& col = column(c);
    col.arrived.onset = onset;
    col.arrived.notes.assign(1, note);
    col.arrived.unplayable.clear();
    refresh_candidates(c);
    const FingeringCandidate* cand = candidates_of(c);
    const FingeringCandidate* best = std::min_element(
        cand, cand + col.count,
        [](const FingeringCandidate& a, const FingeringCandidate& b) { return a.cost < b.cost; });
    on_final(LiveDecision{note.note, onset, best->finger[0], best->position});
  }

  LiveFingeringOptions opt_;
  std::size_t window_, kept_;
  std::vector<Column> columns_;               // per slot
  std::vector<FingeringCandidate> candidate_; // per slot, kept_ each
  std::vector<double> value_;                 // forward value per candidate
  std::vector<int> from_;                     // its best predecessor in the column before
  std::vector<Ranked> ranked_;                // enumerate()'s heap
  std::vector<std::size_t> order_;            // slot of each column; used_ .. end free, the
                                              // last one the late note's
  std::size_t used_ = 0;                      // columns in use
  bool has_final_ = false;                    // column 0 is the last final event
  std::vector<detail::HeldNote> held_;        // keep_held_fingers over the final events
};

} // namespace frethand
