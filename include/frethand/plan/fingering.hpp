// Fingering planner: which finger presses each fretted note, and where the hand sits.
//
// The score is cut into events (fretted notes with the same onset: a single note or a chord).
// Each event gets candidates: a hand position p (the fret under the index finger in
// one-finger-per-fret placement, finger f naturally over fret p + f - 1) and an assignment of
// fingers to its notes. Dynamic programming (Viterbi) picks the candidate sequence of least total
// cost over the whole piece; `plan_fingering_streaming` runs the same DP over a sliding
// look-ahead window and commits one event at a time; live_fingering.hpp runs it on notes that
// arrive one at a time, in fixed storage.
//
// Cost of a candidate (unary) and of a step between candidates (binary), weights in
// FingeringCosts:
//   stretch      per fret a finger sits away from p + f - 1, scaled by the fret's width
//                relative to fret 1 (high frets are narrower, so stretching there is cheaper)
//   ring/little  mild penalties: the ring and little fingers are weaker and less independent
//   barre        one finger across several strings at one fret (index: barre; other fingers:
//                mini-barre on neighbouring strings, more expensive)
//   shift        a change of hand position, plus a cost per fret of shift distance
//   same finger  the same finger on consecutive different frets (a jump without a slide);
//                a slide wants the same finger, so there the cost is charged for a change
// Hard rules: fingers are ordered along the neck (a lower fret never gets a higher finger),
// a finger holds one fret per event, no finger more than 2 frets from its natural fret, and
// annotated fingers are kept (the thumb, 0, only where the input says so).
#pragma once

#include <frethand/plan/score.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

namespace frethand {

struct FingeringCosts {
  double stretch_per_fret = 1.5;
  double ring = 0.15;
  double little = 0.35;
  double barre = 0.8;
  double mini_barre = 2.0;
  double shift = 2.0;
  double shift_per_fret = 0.6;
  double same_finger_new_fret = 2.5;
  double same_finger_new_string = 0.6;
  double slide_finger_change = 3.0;
  int max_fret = 24;
};

// One fretted note of an event: index into Score::notes.
struct EventNote {
  int note = 0;
  int string = 0;
  int fret = 0;
  int annotated = -1; // finger from the file, -1 if none
  bool slides_out = false;
  double end = 0; // when it stops sounding (onset + duration)
};

// The most notes of one event that get fingers (one per string of an 8-string guitar).
inline constexpr std::size_t kMaxFingeredNotes = 8;

struct FingeringCandidate {
  int position = 1;
  std::array<int, kMaxFingeredNotes> finger{}; // per EventNote, same order
  double cost = 0;
};

struct FingeredEvent {
  double onset = 0;
  std::vector<EventNote> notes;
  int position = 1;
  std::vector<int> finger;     // per note of `notes`
  std::vector<int> unplayable; // Score note indices no hand position can reach with the rest
};

struct Fingering {
  std::vector<FingeredEvent> events;
  std::vector<int> finger_of_note;   // per Score note; -1 where the note is not a fretting goal
  std::vector<int> position_of_note; // per Score note: its event's hand position; 0 as above
  std::vector<int> unplayable;       // Score note indices left without a finger (see make_feasible)
  double total_cost = 0;
};

// Notes whose onsets lie this close (seconds) form one event.
inline constexpr double kSameOnset = 1e-3;
// The most frets a finger reaches away from its natural fret (p + f - 1 at hand position p).
inline constexpr int kFingerReach = 2;

// Whether a finger of the hand at position p reaches `fret` (fret > 0).
constexpr bool hand_reaches(int p, int fret) {
  return fret >= p - kFingerReach && fret <= p + 3 + kFingerReach;
}

namespace detail {

inline double fret_width(int fret) {
  const auto width = [](int n) {
    return std::pow(2.0, -(n - 1) / 12.0) - std::pow(2.0, -n / 12.0);
  };
  // Every candidate's cost asks for it: the frets of a neck are computed once.
  static const std::array<double, 37> widths = [&] {
    std::array<double, 37> w{};
    for (std::size_t n = 0; n < w.size(); ++n) w[n] = width(static_cast<int>(n));
    return w;
  }();
  return fret >= 0 && fret < static_cast<int>(widths.size())
             ? widths[static_cast<std::size_t>(fret)]
             : width(fret);
}

// A fretted note as an event holds it; `note` names it (the index into Score::notes).
inline EventNote event_note(const Note& n, int note) {
  return EventNote{note,
                   n.string,
                   n.fret,
                   n.finger ? *n.finger : -1,
                   has(n.techniques, Technique::slide_shift) ||
                       has(n.techniques, Technique::slide_legato),
                   n.onset + n.duration};
}

// Adds a note to the event of its onset. Of two notes on one string at one onset only the
// highest fret can sound; the lower one is kept in the score but gets no finger.
inline void add_event_note(FingeredEvent& e, const EventNote& en) {
  auto same = std::find_if(e.notes.begin(), e.notes.end(),
                           [&](const EventNote& o) { return o.string == en.string; });
  if (same == e.notes.end()) {
    if (e.notes.size() < kMaxFingeredNotes)
      e.notes.push_back(en);
    else
      e.unplayable.push_back(en.note); // more than 8 strings at once
  } else {
    e.unplayable.push_back(en.fret > same->fret ? same->note : en.note);
    if (en.fret > same->fret) *same = en;
  }
}

// Fretted notes grouped by onset (1 ms tolerance).
inline std::vector<FingeredEvent> group_events(const Score& score) {
  std::vector<FingeredEvent> events;
  for (int i = 0; i < static_cast<int>(score.notes.size()); ++i) {
    const Note& n = score.notes[i];
    if (!n.is_fretting_goal()) continue;
    if (events.empty() || n.onset - events.back().onset > kSameOnset) {
      events.push_back(FingeredEvent{});
      events.back().onset = n.onset;
    }
    add_event_note(events.back(), event_note(n, i));
  }
  return events;
}

// Unary cost of fingers `finger` at position p; +inf if a hard rule breaks.
inline double candidate_cost(const FingeredEvent& e, const int* finger, int p,
                             const FingeringCosts& c) {
  const int k = static_cast<int>(e.notes.size());
  double cost = 0;
  for (int i = 0; i < k; ++i) {
    const int f = finger[i];
    const EventNote& n = e.notes[i];
    if (f == 0) continue; // annotated thumb: placed by the performer, not by position
    const int dev = std::abs(n.fret - (p + f - 1));
    if (dev > kFingerReach) return std::numeric_limits<double>::infinity();
    cost += c.stretch_per_fret * dev * fret_width(n.fret) / fret_width(1);
    cost += f == 3 ? c.ring : (f == 4 ? c.little : 0.0);
    for (int j = 0; j < i; ++j) {
      const int g = finger[j];
      const EventNote& m = e.notes[j];
      if (g == 0) continue;
      if (g == f) {
        if (m.fret != n.fret) return std::numeric_limits<double>::infinity();
        // A barre: index anywhere; other fingers only over neighbouring strings.
        if (f != 1 && std::abs(m.string - n.string) != 1)
          return std::numeric_limits<double>::infinity();
      } else if ((m.fret < n.fret) != (g < f) && m.fret != n.fret) {
        return std::numeric_limits<double>::infinity(); // fingers out of order along the neck
      }
    }
  }
  // Barre costs once per barring finger.
  for (int f = 1; f <= 4; ++f) {
    int uses = 0;
    for (int i = 0; i < k; ++i) uses += finger[i] == f;
    if (uses > 1) cost += f == 1 ? c.barre : c.mini_barre;
  }
  return cost;
}

// Calls emit(candidate) for every feasible candidate of the event, in a fixed order.
template <class Emit>
void for_each_candidate(const FingeredEvent& e, const FingeringCosts& c, Emit&& emit) {
  const int k = static_cast<int>(e.notes.size());
  int lowest = 99;
  for (const EventNote& n : e.notes) lowest = std::min(lowest, n.fret);
  // Enumerate finger assignments 1..4 per note (annotated notes fixed), odometer style.
  std::array<int, kMaxFingeredNotes> f{};
  for (int i = 0; i < k; ++i) f[i] = e.notes[i].annotated >= 0 ? e.notes[i].annotated : 1;
  while (true) {
    // Only the positions where each finger reaches its note can pass candidate_cost.
    int first = std::max(1, lowest - 4), last = std::min(c.max_fret, lowest + 1);
    for (int i = 0; i < k; ++i)
      if (f[i] > 0) {
        first = std::max(first, e.notes[i].fret - f[i] + 1 - kFingerReach);
        last = std::min(last, e.notes[i].fret - f[i] + 1 + kFingerReach);
      }
    for (int p = first; p <= last; ++p) {
      const double cost = candidate_cost(e, f.data(), p, c);
      if (std::isfinite(cost)) emit(FingeringCandidate{p, f, cost});
    }
    int i = 0;
    for (; i < k; ++i) {
      if (e.notes[i].annotated >= 0) continue;
      if (++f[i] <= 4) break;
      f[i] = 1;
    }
    if (i == k) break;
  }
}

inline std::vector<FingeringCandidate> candidates(const FingeredEvent& e, const FingeringCosts& c) {
  std::vector<FingeringCandidate> out;
  for_each_candidate(e, c, [&](const FingeringCandidate& f) { out.push_back(f); });
  return out;
}

inline double shift_cost(int from, int to, const FingeringCosts& c) {
  return from == to ? 0.0 : c.shift + c.shift_per_fret * std::abs(from - to);
}

// What the fingers of consecutive events cost: the same finger on a new fret or string, a slide
// that changes finger.
inline double finger_change_cost(const FingeredEvent& a, const FingeringCandidate& ca,
                                 const FingeredEvent& b, const FingeringCandidate& cb,
                                 const FingeringCosts& c) {
  double cost = 0;
  for (std::size_t i = 0; i < a.notes.size(); ++i) {
    for (std::size_t j = 0; j < b.notes.size(); ++j) {
      const EventNote& na = a.notes[i];
      const EventNote& nb = b.notes[j];
      const bool same_finger = ca.finger[i] == cb.finger[j] && ca.finger[i] > 0;
      if (na.slides_out && na.string == nb.string) {
        if (!same_finger) cost += c.slide_finger_change;
        continue;
      }
      if (!same_finger) continue;
      if (na.fret != nb.fret)
        cost += c.same_finger_new_fret;
      else if (na.string != nb.string)
        cost += c.same_finger_new_string;
    }
  }
  return cost;
}

inline double transition_cost(const FingeredEvent& a, const FingeringCandidate& ca,
                              const FingeredEvent& b, const FingeringCandidate& cb,
                              const FingeringCosts& c) {
  return shift_cost(ca.position, cb.position, c) + finger_change_cost(a, ca, b, cb, c);
}

// Viterbi over events [first, last) from an optional fixed predecessor; returns the chosen
// candidate per event and the path cost.
inline double viterbi(const std::vector<FingeredEvent>& events,
                      const std::vector<std::vector<FingeringCandidate>>& cands, std::size_t first,
                      std::size_t last, const FingeringCandidate* before, std::vector<int>& choice,
                      const FingeringCosts& c) {
  const std::size_t n = last - first;
  std::vector<std::vector<double>> best(n);
  std::vector<std::vector<int>> from(n);
  for (std::size_t t = 0; t < n; ++t) {
    const std::size_t e = first + t;
    const auto& cur = cands[e];
    best[t].assign(cur.size(), std::numeric_limits<double>::infinity());
    from[t].assign(cur.size(), -1);
    for (std::size_t j = 0; j < cur.size(); ++j) {
      if (t == 0) {
        best[t][j] = cur[j].cost +
                     (before ? transition_cost(events[e - 1], *before, events[e], cur[j], c) : 0.0);
        continue;
      }
      const auto& prev = cands[e - 1];
      for (std::size_t i = 0; i < prev.size(); ++i) {
        const double v = best[t - 1][i] +
                         transition_cost(events[e - 1], prev[i], events[e], cur[j], c) +
                         cur[j].cost;
        if (v < best[t][j]) best[t][j] = v, from[t][j] = static_cast<int>(i);
      }
    }
  }
  choice.assign(n, 0);
  if (n == 0) return 0;
  const auto& last_best = best[n - 1];
  int j =
      static_cast<int>(std::min_element(last_best.begin(), last_best.end()) - last_best.begin());
  const double total = last_best[j];
  for (std::size_t t = n; t-- > 0;) {
    choice[t] = j;
    j = from[t][j];
  }
  return total;
}

// A note that still sounds keeps its finger. The DP scores events pairwise, so it cannot see a
// chord held under an arpeggio or a strum (one-note events over several onsets): a later note it
// gives a finger that is still holding another goal moves to a free finger within reach (two
// frets of its natural fret, in order along the neck with the held notes), the cheapest by the
// unary costs; with none free, the held note is lifted as before. Only past events are read, so
// the streaming planners get the same repair. `held` never outgrows one note per string.
struct HeldNote {
  double end;
  int finger, string, fret;
};

inline void keep_held_fingers(FingeredEvent& e, std::vector<HeldNote>& held,
                              const FingeringCosts& c) {
  held.erase(std::remove_if(held.begin(), held.end(),
                            [&](const HeldNote& h) { return h.end <= e.onset + kSameOnset; }),
             held.end());
  const int k = static_cast<int>(e.notes.size());
  for (int i = 0; i < k; ++i) {
    const EventNote& n = e.notes[i];
    const auto holds = [&](int f) {
      for (const HeldNote& h : held)
        if (h.finger == f && h.string != n.string) return true; // its own string it gives up
      return false;
    };
    if (n.annotated >= 0 || e.finger[i] <= 0 || !holds(e.finger[i])) continue;
    int best = -1;
    double best_cost = std::numeric_limits<double>::infinity();
    for (int f = 1; f <= 4; ++f) {
      const int dev = std::abs(n.fret - (e.position + f - 1));
      bool ok = dev <= kFingerReach && !holds(f);
      for (int j = 0; j < k && ok; ++j)
        if (j != i && e.finger[j] == f) ok = false;
      for (const HeldNote& h : held)
        if (h.string != n.string && h.fret != n.fret && (h.fret < n.fret) != (h.finger < f))
          ok = false;
      if (!ok) continue;
      const double cost = c.stretch_per_fret * dev * fret_width(n.fret) / fret_width(1) +
                          (f == 3 ? c.ring : (f == 4 ? c.little : 0.0));
      if (cost < best_cost) best_cost = cost, best = f;
    }
    if (best > 0) e.finger[i] = best;
  }
  // The notes this event plays replace what their fingers held.
  for (int i = 0; i < k; ++i) {
    const int f = e.finger[i];
    held.erase(std::remove_if(held.begin(), held.end(),
                              [&](const HeldNote& h) {
                                return h.finger == f || h.string == e.notes[i].string;
                              }),
               held.end());
  }
  for (int i = 0; i < k; ++i) {
    const EventNote& n = e.notes[i];
    if (e.finger[i] > 0) held.push_back(HeldNote{n.end, e.finger[i], n.string, n.fret});
  }
}

inline Fingering assemble(const Score& score, std::vector<FingeredEvent> events,
                          const std::vector<std::vector<FingeringCandidate>>& cands,
                          const std::vector<int>& choice, const FingeringCosts& c) {
  Fingering out;
  out.finger_of_note.assign(score.notes.size(), -1);
  out.position_of_note.assign(score.notes.size(), 0);
  std::vector<HeldNote> held;
  for (std::size_t e = 0; e < events.size(); ++e) {
    const FingeringCandidate& cand = cands[e][choice[e]];
    events[e].position = cand.position;
    events[e].finger.assign(cand.finger.begin(), cand.finger.begin() + events[e].notes.size());
    keep_held_fingers(events[e], held, c);
    for (std::size_t i = 0; i < events[e].notes.size(); ++i) {
      out.finger_of_note[events[e].notes[i].note] = events[e].finger[i];
      out.position_of_note[events[e].notes[i].note] = cand.position;
    }
    out.unplayable.insert(out.unplayable.end(), events[e].unplayable.begin(),
                          events[e].unplayable.end());
  }
  out.events = std::move(events);
  return out;
}

// Events no hand can span (no feasible candidate): keep only the notes within reach of the
// lowest fret, so every remaining note still gets a finger. `enumerate(e)` produces the
// candidates of e where the caller keeps them and returns how many.
template <class Enumerate> void make_feasible(FingeredEvent& e, Enumerate&& enumerate) {
  std::size_t count = enumerate(e);
  while (count == 0 && e.notes.size() > 1) {
    auto highest =
        std::max_element(e.notes.begin(), e.notes.end(),
                         [](const EventNote& a, const EventNote& b) { return a.fret < b.fret; });
    e.unplayable.push_back(highest->note);
    e.notes.erase(highest);
    count = enumerate(e);
  }
  if (count == 0) { // a single note with an impossible annotation: drop the annotation
    e.notes[0].annotated = -1;
    enumerate(e);
  }
}

inline std::vector<std::vector<FingeringCandidate>>
all_candidates(std::vector<FingeredEvent>& events, const FingeringCosts& c) {
  std::vector<std::vector<FingeringCandidate>> cands(events.size());
  for (std::size_t e = 0; e < events.size(); ++e)
    make_feasible(events[e], [&](const FingeredEvent& ev) {
      cands[e] = candidates(ev, c);
      return cands[e].size();
    });
  return cands;
}

} // namespace detail

// Whole-piece optimum.
inline Fingering plan_fingering(const Score& score, const FingeringCosts& costs = {}) {
  std::vector<FingeredEvent> events = detail::group_events(score);
  const auto cands = detail::all_candidates(events, costs);
  std::vector<int> choice;
  const double total = detail::viterbi(events, cands, 0, events.size(), nullptr, choice, costs);
  Fingering f = detail::assemble(score, std::move(events), cands, choice, costs);
  f.total_cost = total;
  return f;
}

// Streaming: at each event, optimise over the next `window` events given what was committed,
// and commit only the first.
inline Fingering plan_fingering_streaming(const Score& score, std::size_t window,
                                          const FingeringCosts& costs = {}) {
  std::vector<FingeredEvent> events = detail::group_events(score);
  const auto cands = detail::all_candidates(events, costs);
  std::vector<int> committed(events.size(), 0), choice;
  double total = 0;
  for (std::size_t e = 0; e < events.size(); ++e) {
    const FingeringCandidate* before = e > 0 ? &cands[e - 1][committed[e - 1]] : nullptr;
    detail::viterbi(events, cands, e, std::min(events.size(), e + std::max<std::size_t>(window, 1)),
                    before, choice, costs);
    committed[e] = choice[0];
    total += cands[e][committed[e]].cost +
             (before ? detail::transition_cost(events[e - 1], *before, events[e],
                                               cands[e][committed[e]], costs)
                     : 0.0);
  }
  Fingering f = detail::assemble(score, std::move(events), cands, committed, costs);
  f.total_cost = total;
  return f;
}

} // namespace frethand
