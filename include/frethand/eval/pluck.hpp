// Pluck accuracy of a picking hand (docs/architecture.md §3, "Plucks and the pluck metric").
//
// Which notes are plucked: every tabbed note except a legato target (the previous note on its
// string, in its track, carries hammer_on, pull_off or slide_legato and still sounds at its
// onset, or ends at most `legato_gap` before it) and a tapped note (the fretting hand's or the
// right hand's tap sounds it without a pluck). Tied continuations are already merged into their
// first note by the readers (Technique::tie_origin), so they are never plucked either.
//
// A pluck event: a picking element (the plectrum's tip, or a fingertip pad of thumb, index,
// middle or ring) crosses a string's plane, the plane through the string perpendicular to the
// strings' plane (the string is pushed sideways and released), between two frames, while the
// element reaches the string: its bottom (tip, or pad centre minus pad radius) at most at the
// string's top, and above the body, at a z between nut and bridge. The event's time is
// interpolated linearly between the frames. Events are matched to plucked (string, onset) pairs
// within +-1 frame, each pair and event at most once; precision = matched events / events,
// recall = matched pairs / pairs, timing p90 = the 90th percentile of |event - onset| of the
// matches.
//
// Intrusion: outside the pluck windows (a plucked note's onset +- `pluck_window`, for its string
// and the picking elements), no right-hand segment (bones and metacarpals as capsules of the pad
// radius, the plectrum as a segment of its thickness, the forearm as its bone from the elbow
// to the wrist) may hold a string inside it, and no point of it may lie inside the body, the
// bridge or the end of the fretboard.
#pragma once

#include <frethand/core/frames.hpp>
#include <frethand/core/guitar_body.hpp>
#include <frethand/core/hand.hpp>
#include <frethand/plan/goals.hpp>
#include <frethand/plan/score.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <utility>
#include <vector>

namespace frethand {

constexpr Technique kLegatoOut =
    Technique::hammer_on | Technique::pull_off | Technique::slide_legato;

// Per note of `score` (sorted by onset): whether the picking hand plucks it.
inline std::vector<bool> plucked_notes(const Score& score, double legato_gap = 0.05) {
  std::vector<bool> plucked(score.notes.size(), false);
  std::map<std::pair<int, int>, std::size_t> last; // (track, string) -> latest note
  for (std::size_t i = 0; i < score.notes.size(); ++i) {
    const Note& n = score.notes[i];
    if (!n.has_tab()) continue;
    const auto key = std::make_pair(n.track, n.string);
    bool legato_target = false;
    if (const auto it = last.find(key); it != last.end()) {
      const Note& p = score.notes[it->second];
      legato_target = has(p.techniques, kLegatoOut) && p.onset < n.onset &&
                      p.onset + p.duration + legato_gap >= n.onset;
    }
    plucked[i] = !legato_target && !has(n.techniques, Technique::tapped);
    last[key] = i;
  }
  return plucked;
}

// One plucked (string, onset), deduplicated across tracks.
struct PluckTarget {
  int string = 0;
  double onset = 0;
};

inline std::vector<PluckTarget> pluck_targets(const Score& score) {
  const std::vector<bool> plucked = plucked_notes(score);
  std::vector<PluckTarget> out;
  for (std::size_t i = 0; i < score.notes.size(); ++i)
    if (plucked[i]) out.push_back(PluckTarget{score.notes[i].string, score.notes[i].onset});
  std::sort(out.begin(), out.end(), [](const PluckTarget& a, const PluckTarget& b) {
    return a.string != b.string ? a.string < b.string : a.onset < b.onset;
  });
  out.erase(std::unique(out.begin(), out.end(),
                        [](const PluckTarget& a, const PluckTarget& b) {
                          return a.string == b.string && std::abs(a.onset - b.onset) < 1e-6;
                        }),
            out.end());
  return out;
}

// The right hand of one frame as the metric sees it, in the fretboard frame: its joints, the
// plectrum if held, and which points pluck.
constexpr int kMaxPluckElements = 5;
struct RightHandFrame {
  std::array<Vec3, kJointCount> joint{};
  bool has_plectrum = false;
  Vec3 plectrum_grip{0.0}, plectrum_tip{0.0};
  int elements = 0;                                   // picking elements this frame
  std::array<Vec3, kMaxPluckElements> element{};      // their points
  std::array<double, kMaxPluckElements> radius{};     // 0 for the plectrum's tip, else the pad's
  std::array<int, kMaxPluckElements> element_joint{}; // the tip joint, or -1 for the plectrum
  // The forearm, a bone from the elbow to the wrist over its contact on the body's edge
  // (picking_hand.hpp).
  bool has_forearm = false;
  Vec3 forearm_contact{0.0}, forearm_elbow{0.0};
};

struct PluckEvent {
  int string = 0;
  double time = 0;
};

struct PluckResult {
  std::size_t events = 0, targets = 0, matched = 0;
  double precision = 0, recall = 0, f1 = 0;
  double timing_p90_ms = 0;
  double max_string_intrusion = 0;          // metres, outside the pluck windows
  double max_body_intrusion = 0;            // metres
  std::vector<PluckEvent> unmatched_events; // false plucks
  std::vector<PluckTarget> missed;          // notes not plucked in time
};

struct PluckOptions {
  double pluck_window = 0.1; // s either side of a plucked onset
  GuitarBody body;
};

// Pluck events between two frames of one element (appended to `out`).
inline void detect_crossings(const Fretboard& board, const GuitarBody& body, const Vec3& a,
                             const Vec3& b, double radius, double t0, double t1,
                             std::vector<PluckEvent>& out) {
  for (int s = 1; s <= board.string_count(); ++s) {
    const double da = a.x - board.string_x(s, a.z), db = b.x - board.string_x(s, b.z);
    // Sides: a point exactly on the plane counts as the -x side, so that a crossing through a
    // frame's point is one event, not two.
    if ((da > 0) == (db > 0)) continue;
    const double u = da / (da - db);
    const Vec3 p = a + (b - a) * u;
    const double bottom = p.y - radius;
    if (bottom > board.string_height || bottom < body.top || p.z < 0 || p.z > board.scale_length)
      continue;
    out.push_back(PluckEvent{s, t0 + (t1 - t0) * u});
  }
}

// The capsules of a right-hand frame: (from, to, radius, the joint it ends at or -1 for the
// plectrum). The forearm is its bone, a segment from the elbow over the body's edge.
template <class F> void for_each_right_hand_segment(const RightHandFrame& f, double pad, F visit) {
  for (int j = 1; j < kJointCount; ++j) visit(f.joint[kParent[j]], f.joint[j], pad, j);
  if (f.has_plectrum) visit(f.plectrum_grip, f.plectrum_tip, 0.0004, -1);
  if (f.has_forearm) visit(f.forearm_elbow, f.joint[wrist], 0.0, int(wrist));
}

template <class FrameRange>
PluckResult evaluate_plucks(const FrameRange& frames, double fps, const Score& score,
                            const Fretboard& board, const HandSkeleton& hand,
                            const PluckOptions& opt = {}) {
  PluckResult r;
  const std::vector<PluckTarget> targets = pluck_targets(score);
  std::vector<PluckEvent> events;
  // Pluck windows per string, sorted by onset (targets are sorted by string, then onset).
  const auto in_window = [&](int string, double t) {
    const auto from =
        std::lower_bound(targets.begin(), targets.end(), PluckTarget{string, t - opt.pluck_window},
                         [](const PluckTarget& a, const PluckTarget& b) {
                           return a.string != b.string ? a.string < b.string : a.onset < b.onset;
                         });
    return from != targets.end() && from->string == string && from->onset <= t + opt.pluck_window;
  };
  const RightHandFrame* previous = nullptr;
  std::size_t k = 0;
  for (const RightHandFrame& f : frames) {
    const double t = static_cast<double>(k) / fps;
    if (previous && previous->elements == f.elements)
      for (int e = 0; e < f.elements; ++e)
        detect_crossings(board, opt.body, previous->element[e], f.element[e], f.radius[e],
                         t - 1.0 / fps, t, events);
    for_each_right_hand_segment(
        f, hand.pad_radius, [&](const Vec3& a, const Vec3& b, double radius, int joint) {
          const bool picking = joint < 0 || joint == thumb_tip || joint == index_tip ||
                               joint == middle_tip || joint == ring_tip;
          for (int s = 1; s <= board.string_count(); ++s) {
            if (picking && in_window(s, t)) continue;
            r.max_string_intrusion =
                std::max(r.max_string_intrusion, string_intrusion(board, s, a, b, radius));
          }
          for (int i = 0; i <= 4; ++i) {
            const Vec3 p = a + (b - a) * (i / 4.0) - Vec3(0, radius, 0);
            r.max_body_intrusion = std::max(r.max_body_intrusion, opt.body.solid_depth(board, p));
          }
        });
    previous = &f;
    ++k;
  }
  // Match per string, in time order: each target takes the nearest free event within a frame.
  const double tolerance = 1.0 / fps + 1e-9;
  std::sort(events.begin(), events.end(), [](const PluckEvent& a, const PluckEvent& b) {
    return a.string != b.string ? a.string < b.string : a.time < b.time;
  });
  std::vector<bool> used(events.size(), false);
  std::vector<double> errors;
  for (const PluckTarget& target : targets) {
    std::size_t best = events.size();
    for (auto it = std::lower_bound(
             events.begin(), events.end(), PluckEvent{target.string, target.onset - tolerance},
             [](const PluckEvent&a, const PluckEvent&b) {
               return a.string != b.string ? a.string < b.string : a.time < b.time;
             });
         it != events.end() && it->string == target.string && it->time <= target.onset + tolerance;
         ++it) {
      const std::size_t i = static_cast<std::size_t>(it - events.begin());
      if (!used[i] && (best == events.size() || std::abs(it->time - target.onset) <
                                                    std::abs(events[best].time - target.onset)))
        best = i;
    }
    if (best == events.size()) {
      r.missed.push_back(target);
      continue;
    }
    used[best] = true;
    errors.push_back(std::abs(events[best].time - target.onset));
  }
  for (std::size_t i = 0; i < events.size(); ++i)
    if (!used[i]) r.unmatched_events.push_back(events[i]);
  r.events = events.size();
  r.targets = targets.size();
  r.matched = errors.size();
  r.precision = r.events ? double(r.matched) / double(r.events) : (r.targets ? 0.0 : 1.0);
  r.recall = r.targets ? double(r.matched) / double(r.targets) : 1.0;
  r.f1 = r.precision + r.recall > 0 ? 2 * r.precision * r.recall / (r.precision + r.recall) : 0.0;
  if (!errors.empty()) {
    std::sort(errors.begin(), errors.end());
    const std::size_t at =
        std::min(errors.size() - 1, static_cast<std::size_t>(std::ceil(0.9 * errors.size())) - 1);
    r.timing_p90_ms = errors[at] * 1000.0;
  }
  return r;
}

} // namespace frethand
