// Procedural performer: a fretting hand from a Score with no learned weights (in the spirit of
// Handrix, ElKoura & Singh 2003). It is also the teacher that makes our synthetic training takes
// (the paper trains on optical capture we do not have; docs/architecture.md §4).
//
//   fingering.hpp           which finger presses which note, hand position per event
//   keyframe_wrist()        per event, the wrist placement that lets the assigned fingertips reach
//                           their goals without touching the board elsewhere, as still as possible
//   FingertipSchedule       per finger, timed waypoints in the fretboard frame: hover above the
//                           goal, press a little before the onset, hold, lift just before the end
//   perform_procedural()    per frame: minimum-jerk wrist and fingertip paths, then two-bone IK
//                           per finger (ik.hpp) with limits; the thumb rests behind the neck
//
// Timing (ProceduralOptions): press and lift are timed so that the pad crosses the contact
// threshold of metrics.hpp (2 mm above the string) `contact_lead` before the onset and before
// the note's end: a frame on the onset sees the note pressed, a frame on its end sees it lifted.
// The press itself starts a few frames earlier (press_time) and lands just after the onset. Press
// and lift take `press_time` / `lift_time` (minimum jerk), and shrink down to `min_motion_time`
// when notes come faster. Speeds are bounded by `max_fingertip_speed` and `max_wrist_speed` (human
// fingertip and hand-shift speeds of roughly 1-2 m/s and 1 m/s); a move that would need more starts
// earlier.
#pragma once

#include <frethand/core/frames.hpp>
#include <frethand/core/fretboard.hpp>
#include <frethand/core/hand.hpp>
#include <frethand/core/picking_hand.hpp>
#include <frethand/eval/metrics.hpp>
#include <frethand/perform/ik.hpp>
#include <frethand/perform/ik_refine.hpp>
#include <frethand/perform/neck_clearance.hpp>
#include <frethand/plan/fingering.hpp>
#include <frethand/plan/score.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

namespace frethand {

// The teacher's tuning of the neck clearance: up to 6 fixed 2 mm steps a frame, fading by 0.85 a
// frame (the training takes were made with it; the IK refinement steps by the intrusion).
inline NeckClearanceOptions procedural_neck_clearance() {
  NeckClearanceOptions o;
  o.max_attempts = 6;
  o.fade = 0.85;
  o.step = 0.002;
  o.step_per_intrusion = 0.0;
  return o;
}

struct ProceduralOptions {
  double fps = 60.0;
  double contact_lead = 0.001; // contact starts and ends this long before onset and end
  double press_time = 0.045;
  double lift_time = 0.040;
  double min_motion_time = 0.015;
  // Pad bottom above the unpressed string top for a lifted finger, index..little: just clear of
  // the strings, outside the metric's 2 mm contact band; the little finger, with the least
  // independent extensor, rests highest (a real guitarist's fingers hover a median 1.4-5.7 mm
  // above their pressing height).
  std::array<double, kFingerCount> hover_height{0.0030, 0.0028, 0.0030, 0.0042};
  double max_fingertip_speed = 1.5;
  double max_wrist_peak_speed = 0.55; // peak of a minimum-jerk shift (1.875 x its mean speed)
  double shift_time = 0.36;           // a 3 cm position shift (a human takes about 0.2-0.35 s)
  double min_shift_time = 0.20;       // the fastest shift when the music leaves no more time
  double min_adjust_time = 0.12;      // a small wrist adjustment inside one position
  // A shift leaves at most this share of the previous event's time for the move (the previous
  // notes sound for the rest), and a pressing finger holds its note while the wrist has moved
  // less than `drag_tolerance` (the finger stretches), then lifts.
  double max_shift_share = 0.9;
  double drag_tolerance = 0.022;
  double shift_lookback = 0.6; // s before the landing event a shift may begin
  // A long jump does not take longer than this: guitarists hold the note and then jump fast
  // (peak hand speeds of about 1 m/s over 15-20 cm, in 0.3-0.45 s), while short shifts keep
  // their slower, distance-graded time (`shift_time`). The peak-speed bound above is what a
  // median shift respects, not every long jump.
  double max_shift_time = 0.42;
  // A shift lifts the previous notes no earlier than this share of the time from their onset to
  // the landing where the move can be shortened for it, down to `shift_time` (a jump is never
  // quicker than a short shift, which keeps the median shift human): a guitarist holds the notes
  // and leaves late rather than cutting them short for a slow move.
  double shift_hold_share = 0.8;
  double hover_clearance_margin = 0.0008; // a lifted pad stays this far above the contact band
  // A free finger follows this share of its neighbours' lift or press (the fingers share
  // tendons and muscle bellies), never into the contact band.
  double finger_coupling = 0.25;
  // The wrist is never frozen: a slow drift (three sines per axis, 0.1-0.5 Hz) of about this
  // amplitude, which the fingers absorb; smooth, so it adds no per-frame jitter.
  double drift_amplitude = 0.0008;
  // Seeds the drift and a per-move variation of the shift duration (+-`shift_time_variation`):
  // the same seed gives the same take, other seeds a different but equally good one.
  std::uint64_t seed = 1;
  double shift_time_variation = 0.12;
  double tail = 0.5; // seconds rendered after the last note ends
  FingeringCosts fingering;
  ContactOptions contact; // the metric's contact rule that press and lift are timed against
  NeckClearanceOptions clear_neck = procedural_neck_clearance();
};

struct Performance {
  double fps = 60.0;
  std::vector<Pose> poses;
  Fingering fingering;
};

// Minimum-jerk blend factor for s in [0, 1] (Flash & Hogan 1985).
inline double minimum_jerk(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * s * (10.0 + s * (-15.0 + 6.0 * s));
}

// The s in [0, 1] with minimum_jerk(s) = y (the blend is monotone; bisection).
inline double minimum_jerk_inverse(double y) {
  double lo = 0, hi = 1;
  for (int i = 0; i < 60; ++i) (minimum_jerk(0.5 * (lo + hi)) < y ? lo : hi) = 0.5 * (lo + hi);
  return 0.5 * (lo + hi);
}

namespace detail {

// A deterministic uniform number in [0, 1) from a seed and a counter (SplitMix64), the same on
// every platform and standard library.
inline double seeded_uniform(std::uint64_t seed, std::uint64_t counter) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (counter + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) * 0x1.0p-53;
}

// The wrist's slow drift at time t: per axis three sines of seeded frequency (0.1-0.5 Hz) and
// phase, summing to about `amplitude`.
struct WristDrift {
  std::array<double, 9> frequency{}, phase{};
  double amplitude = 0;
  WristDrift(std::uint64_t seed, double amp) : amplitude(amp) {
    for (std::size_t i = 0; i < frequency.size(); ++i) {
      frequency[i] = 0.1 + 0.4 * seeded_uniform(seed, 2 * i);
      phase[i] = 2.0 * kPi * seeded_uniform(seed, 2 * i + 1);
    }
  }
  Vec3 at(double t) const {
    Vec3 d(0.0);
    for (int axis = 0; axis < 3; ++axis)
      for (int j = 0; j < 3; ++j) {
        const std::size_t i = static_cast<std::size_t>(3 * axis + j);
        d[axis] += amplitude / 1.7 * portable::sin(2.0 * kPi * frequency[i] * t + phase[i]);
      }
    return d;
  }
};

struct Waypoint {
  double time;
  Vec3 position;
};

// Piecewise minimum-jerk path through timed waypoints (held before the first / after the last).
inline Vec3 sample_path(const std::vector<Waypoint>& w, double t) {
  if (w.empty()) return Vec3(0.0);
  if (t <= w.front().time) return w.front().position;
  if (t >= w.back().time) return w.back().position;
  const auto next = std::upper_bound(w.begin(), w.end(), t,
                                     [](double v, const Waypoint& p) { return v < p.time; });
  const Waypoint& b = *next;
  const Waypoint& a = *(next - 1);
  const double span = b.time - a.time;
  const double s = span > 0 ? (t - a.time) / span : 1.0;
  return a.position + (b.position - a.position) * minimum_jerk(s);
}

// Where finger's pad centre hovers over a goal (pressing it: pad_contact_point, metrics.hpp).
inline Vec3 hover_point(const Fretboard& board, const HandSkeleton& hand,
                        const ProceduralOptions& o, int finger, int string, int fret) {
  const Vec3 g = board.goal_point(string, std::clamp(fret, 1, board.fret_count));
  return Vec3(g.x, board.string_height + o.hover_height[finger - 1] + hand.pad_radius, g.z);
}

// A finger meant to be off the strings (its target pad bottom above `clear_bottom`) whose
// reachable pose still dips below it (the closest point of an out-of-reach target can) is
// aimed higher until its pad clears: a lifted finger must never touch a string it does not press.
inline void keep_clear_of_strings(const HandSkeleton& hand, const Fretboard& board,
                                  const JointLimits& limits, Pose& p, int finger, Vec3 target,
                                  double contact_threshold, double clear_bottom) {
  if (target.y - hand.pad_radius <= board.string_height + contact_threshold) return;
  for (int retry = 0; retry < 3; ++retry) {
    const double bottom =
        forward_kinematics(hand, p).position[fingertip_joint(finger)].y - hand.pad_radius;
    if (bottom >= clear_bottom) return;
    // Higher alone may be out of reach (the knuckle cannot extend further): curl, which lifts
    // the tip and draws it towards the palm.
    const Vec3 tip = forward_kinematics(hand, p).position[fingertip_joint(finger)];
    Vec3 to_palm = wrist_position(p) - tip;
    to_palm.y = 0;
    const double deficit = clear_bottom - bottom + 0.0005;
    target = tip + Vec3(0, 2 * deficit, 0) + glm::normalize(to_palm) * (2 * deficit);
    place_fingertip(hand, board, limits, p, finger, target);
  }
}

// Wrist placement: position, and a roll about the hand's own x axis (pronation/supination) on
// top of the rest orientation, which tilts the knuckle line so the little finger can clear the
// edge of the neck on the low strings.
struct WristPose {
  Vec3 position{0.0};
  double roll = 0;
};

// p's wrist set to w; p's wrist rotation is taken as the rest orientation that w.roll turns.
// Euler angles are kept within pi of the rest angles, so that a path never wraps.
inline Pose with_wrist(Pose p, const WristPose& w) {
  const Vec3 rest = euler_at(p, pose_index::wrist_rotation);
  const Vec3 e = matrix_to_euler(euler_to_matrix(rest) * axis_rotation(0, w.roll));
  for (int i = 0; i < 3; ++i) {
    p[pose_index::wrist_position + i] = w.position[i];
    p[pose_index::wrist_rotation + i] = rest[i] + std::remainder(e[i] - rest[i], 2.0 * kPi);
  }
  return p;
}

// The thumb rests on the back of the neck: thumb angles (in the hand frame) chosen once so that
// the thumb pad sits behind the neck for the rest pose.
inline void place_thumb(const HandSkeleton& hand, const Fretboard& board, Pose& rest) {
  const Vec3 wrist = wrist_position(rest);
  const Vec3 target(0.0, -board.neck.thickness - hand.pad_radius, wrist.z - 0.02);
  place_thumb_on_grid(hand, rest, target);
  rest[pose_index::thumb_pip] = 0.25;
  rest[pose_index::thumb_dip] = 0.2;
}

// Cost of a wrist placement for an event: the assigned fingertips must reach their contact
// points (dominant), the free ones their hover points over their natural frets (one finger per
// fret), no finger may enter the neck, joints should sit mid-range, and the wrist should stay
// near the previous placement.
struct EventTargets {
  std::array<Vec3, kFingerCount + 1> target{};
  std::array<Vec3, kFingerCount + 1> approach{}; // hover point above the goal, pressing fingers
  std::array<bool, kFingerCount + 1> pressing{};
};

inline double wrist_cost(const HandSkeleton& hand, const Fretboard& board,
                         const JointLimits& limits, const Pose& base, const WristPose& w,
                         const EventTargets& targets, const WristPose* previous) {
  Pose p = with_wrist(base, w);
  double cost = 0;
  for (int finger = 1; finger <= kFingerCount; ++finger) {
    const FingerIkResult r = solve_finger_ik(hand, limits, p, finger, targets.target[finger], 1e-4,
                                             IkSearch::closed_form);
    cost += (targets.pressing[finger] ? 1e6 : 1e4) * r.error * r.error;
    const int m = pose_index::mcp(finger);
    const double pip = p[pose_index::pip(finger)] - 1.0;
    cost += 0.5 * p[m + 1] * p[m + 1] + 0.2 * pip * pip;
  }
  double pen = finger_penetration(forward_kinematics(hand, p), board, hand);
  // The pressing fingers also approach from above their goals: that pose must be clear too.
  for (int finger = 1; finger <= kFingerCount; ++finger) {
    if (!targets.pressing[finger]) continue;
    solve_finger_ik(hand, limits, p, finger, targets.approach[finger], 1e-4, IkSearch::closed_form);
  }
  pen = std::max(pen, finger_penetration(forward_kinematics(hand, p), board, hand));
  cost += 1e7 * pen * pen + 1e3 * pen;
  if (previous) {
    const Vec3 d = w.position - previous->position;
    cost += 1e4 * glm::dot(d, d); // 1 cm of wrist travel costs as much as 1 cm of hover error
  }
  return cost;
}

inline WristPose keyframe_wrist(const HandSkeleton& hand, const Fretboard& board,
                                const JointLimits& limits, const Pose& base, const FingeredEvent& e,
                                const EventTargets& targets, const WristPose* previous) {
  WristPose centre;
  centre.position = wrist_position(base);
  // Centre the hand's span (frets p .. p+3) along the neck; the knuckles are spread about the
  // hand's z axis, which the rest orientation turns to the fretboard's -z.
  const int p = std::clamp(e.position, 1, board.fret_count - 3);
  centre.position.z = 0.5 * (board.goal_point(1, p).z + board.goal_point(1, p + 3).z);
  WristPose best = previous ? *previous : centre;
  double best_cost = wrist_cost(hand, board, limits, base, best, targets, previous);
  // A coarse position grid around the span centre, then finer ones around the best, with a roll
  // sweep between the levels.
  constexpr double step[3] = {0.01, 0.004, 0.0015};
  constexpr int reach[3] = {3, 2, 2};
  constexpr double roll_step[2] = {0.1, 0.03};
  constexpr int roll_reach[2] = {4, 2};
  const auto consider = [&](const WristPose& w) {
    const double c = wrist_cost(hand, board, limits, base, w, targets, previous);
    if (c < best_cost) best_cost = c, best = w;
  };
  for (int level = 0; level < 3; ++level) {
    WristPose around = level == 0 ? centre : best;
    around.roll = best.roll;
    const int n = reach[level];
    for (int dz = -n; dz <= n; ++dz)
      for (int dx = -n; dx <= n; ++dx)
        for (int dy = -n; dy <= n; ++dy) {
          WristPose w = around;
          w.position += Vec3(dx, dy, dz) * step[level];
          consider(w);
        }
    if (level == 2) break;
    const WristPose at = best;
    for (int r = -roll_reach[level]; r <= roll_reach[level]; ++r) {
      WristPose w = at;
      w.roll = std::clamp(at.roll + r * roll_step[level], -0.6, 0.6);
      consider(w);
    }
  }
  return best;
}

// Per finger, the waypoints of its pad centre.
struct FingerPlan {
  std::vector<Waypoint> path;
};

struct PressInterval {
  double start, end; // contact from start to end
  int string, fret;
  bool slides_out;
};

// Per finger, the event note its fingertip presses (-1: none). A finger holding several notes
// (a barre, a mini-barre) lays its flat across them with the tip on the lowest-pitched string,
// as a guitarist's barre does; one target per finger keeps the tip from being pulled between
// strings, where it presses none.
inline std::array<int, kFingerCount + 1> fingertip_notes(const FingeredEvent& e) {
  std::array<int, kFingerCount + 1> tip;
  tip.fill(-1);
  for (std::size_t i = 0; i < e.notes.size(); ++i) {
    const int f = std::max(1, e.finger[i]); // an annotated thumb note is played by the index
    if (tip[f] < 0 || e.notes[i].string > e.notes[static_cast<std::size_t>(tip[f])].string)
      tip[f] = static_cast<int>(i);
  }
  return tip;
}

} // namespace detail

inline Performance perform_procedural(const Score& score, const Fretboard& board,
                                      const HandSkeleton& hand, const ProceduralOptions& o = {}) {
  using namespace detail;
  Performance perf;
  perf.fps = o.fps;
  perf.fingering = plan_fingering(score, o.fingering);
  const auto& events = perf.fingering.events;
  const JointLimits limits = table2_limits();

  Pose base = rest_pose();
  place_thumb(hand, board, base);

  // Free fingers hover over their natural fret (p + f - 1) above the event's middle string.
  const auto home = [&](const FingeredEvent& e, int finger) {
    int string = 0;
    for (const EventNote& n : e.notes) string += n.string;
    const int count = static_cast<int>(e.notes.size());
    string = count == 0 ? 3 : (string + count / 2) / count;
    return hover_point(board, hand, o, finger, string, e.position + finger - 1);
  };

  // 1. Wrist keyframes, one per event. Notes of earlier events that still sound (a chord's tones
  //    under an arpeggio or a strum, a held bass) stay pressing targets while their finger plays
  //    nothing new and their fret is within the event's reach (two frets of the finger's natural
  //    fret, as in the planner): the wrist then stays where they can be held, instead of
  //    following each one-note event and dragging the chord off its strings.
  struct Sounding {
    double end;
    int finger, string, fret;
  };
  std::vector<Sounding> sounding;
  // Per event and finger: the finger's note joins the barre it already holds at that fret (a
  // strummed or arpeggiated barre chord); its tip stays where it is and keeps pressing.
  std::vector<std::array<bool, kFingerCount + 1>> barre_held(events.size());
  std::vector<WristPose> wrist(events.size());
  for (std::size_t e = 0; e < events.size(); ++e) {
    EventTargets targets;
    for (int f = 1; f <= kFingerCount; ++f) targets.target[f] = home(events[e], f);
    const double onset = events[e].onset;
    const auto tip = fingertip_notes(events[e]);
    std::array<bool, kFingerCount + 1> playing{};
    for (int f = 1; f <= kFingerCount; ++f) {
      if (tip[f] < 0) continue;
      const EventNote& en = events[e].notes[static_cast<std::size_t>(tip[f])];
      const Note& n = score.notes[en.note];
      for (Sounding& s : sounding)
        if (s.finger == f && s.fret == en.fret && s.string != en.string &&
            s.end > onset + o.press_time) {
          barre_held[e][f] = true;
          s.end = std::max(s.end, n.onset + n.duration);
        }
      playing[f] = !barre_held[e][f];
    }
    sounding.erase(std::remove_if(sounding.begin(), sounding.end(),
                                  [&](const Sounding& s) {
                                    return s.end <= onset + o.press_time || playing[s.finger] ||
                                           std::abs(s.fret - (events[e].position + s.finger - 1)) >
                                               2;
                                  }),
                   sounding.end());
    for (const Sounding& s : sounding) {
      targets.target[s.finger] = pad_contact_point(board, hand, s.string, s.fret);
      targets.approach[s.finger] = hover_point(board, hand, o, s.finger, s.string, s.fret);
      targets.pressing[s.finger] = true;
    }
    for (int f = 1; f <= kFingerCount; ++f) {
      if (!playing[f]) continue;
      const EventNote& en = events[e].notes[static_cast<std::size_t>(tip[f])];
      targets.target[f] = pad_contact_point(board, hand, en.string, en.fret);
      targets.approach[f] = hover_point(board, hand, o, f, en.string, en.fret);
      targets.pressing[f] = true;
      const Note& n = score.notes[en.note];
      sounding.push_back(Sounding{n.onset + n.duration, f, n.string, n.fret});
    }
    wrist[e] =
        keyframe_wrist(hand, board, limits, base, events[e], targets, e ? &wrist[e - 1] : nullptr);
  }

  // 2. Wrist moves between keyframes. A move lands half a press before its event's onset and
  //    takes a human time: minimum jerk (bell-shaped speed) with a bounded peak speed, about a
  //    quarter second for a shift of 2 cm or more (Flash & Hogan 1985). It starts that long before
  //    it lands, but not before the previous event has sounded for its share of the time between
  //    the two; the fingers still pressing hold their notes until the wrist has moved
  //    `drag_tolerance` away, then lift (`release`). A long jump is capped at `max_shift_time`
  //    and shortened further so that the release comes after `shift_hold_share` of the previous
  //    notes' time.
  struct WristMove {
    double start = 0, land = 0, release = 0;
  };
  std::vector<WristMove> moves(events.size());
  for (std::size_t e = 0; e < events.size(); ++e) {
    WristMove& m = moves[e];
    m.land = events[e].onset - 0.5 * o.press_time;
    m.start = m.land;
    m.release = std::numeric_limits<double>::infinity();
    if (e == 0) continue;
    const double dist = glm::length(wrist[e].position - wrist[e - 1].position);
    // Longer moves take longer, less than in proportion (a 3 cm shift takes shift_time).
    const double wanted = std::max({o.shift_time * std::sqrt(dist / 0.03), o.min_adjust_time,
                                    1.875 * dist / o.max_wrist_peak_speed});
    // A shift may begin during earlier events the hand plays from the same place (the fingers
    // hold them while the wrist has moved less than `drag_tolerance`), up to `shift_lookback`.
    std::size_t from = e - 1;
    while (from > 0 && events[e].onset - events[from - 1].onset <= o.shift_lookback &&
           glm::length(wrist[from].position - wrist[from - 1].position) < o.drag_tolerance)
      --from;
    const double previous = events[from].onset;
    const double allowed = std::max(o.max_shift_share * (m.land - previous),
                                    std::min(o.min_shift_time, m.land - previous));
    const double variation =
        1.0 + o.shift_time_variation * (2.0 * seeded_uniform(o.seed ^ 0x5348494654ull, e) - 1.0);
    // Where along the move the pressing fingers give up their notes (1: they never do).
    const double release_at =
        dist > o.drag_tolerance ? minimum_jerk_inverse(o.drag_tolerance / dist) : 1.0;
    const double sounding = m.land - events[e - 1].onset;
    const double hold =
        release_at < 1.0
            ? std::max(o.shift_time, (1.0 - o.shift_hold_share) * sounding / (1.0 - release_at))
            : wanted;
    const double duration =
        std::min({std::min(wanted, o.max_shift_time) * variation, hold, allowed});
    m.start = m.land - duration;
    m.release = release_at < 1.0 ? m.start + duration * release_at : m.release;
  }
  // The first move after time t that starts before `end`: a note sounding then lifts at its
  // release.
  // The search starts at the first event after the onset and stops once no later move starts
  // before `end` (earliest_start: the earliest start of move e or any after it).
  std::vector<double> earliest_start(events.size() + 1, std::numeric_limits<double>::infinity());
  for (std::size_t e = events.size(); e-- > 1;)
    earliest_start[e] = std::min(earliest_start[e + 1], moves[e].start);
  const auto released_by = [&](double onset, double end) {
    auto e = static_cast<std::size_t>(
        std::upper_bound(events.begin(), events.end(), onset,
                         [](double t, const FingeredEvent& ev) { return t < ev.onset; }) -
        events.begin());
    for (e = std::max<std::size_t>(e, 1); e < events.size() && earliest_start[e] < end; ++e)
      if (moves[e].start < end) return std::min(end, std::max(moves[e].release, onset));
    return end;
  };

  // 3. Contact intervals per finger, from the notes they are assigned: the pad crosses the contact
  //    threshold (metrics.hpp) `contact_lead` before the onset and before the (possibly released)
  //    end.
  std::array<std::vector<PressInterval>, kFingerCount + 1> presses;
  for (std::size_t k = 0; k < events.size(); ++k) {
    const FingeredEvent& e = events[k];
    const auto tip = fingertip_notes(e);
    for (int finger = 1; finger <= kFingerCount; ++finger) {
      if (tip[finger] < 0) continue;
      const EventNote& en = e.notes[static_cast<std::size_t>(tip[finger])];
      const Note& n = score.notes[en.note];
      const double end = released_by(n.onset, n.onset + n.duration);
      if (barre_held[k][finger]) {
        presses[finger].back().end = std::max(presses[finger].back().end, end - o.contact_lead);
        continue;
      }
      presses[finger].push_back(PressInterval{n.onset - o.contact_lead, end - o.contact_lead,
                                              n.string, n.fret, en.slides_out});
    }
  }

  // Per finger, where along a minimum-jerk press / lift its pad crosses the contact threshold.
  const double pressed_bottom = board.pressed_height();
  std::array<double, kFingerCount + 1> press_crossing{}, lift_crossing{};
  for (int f = 1; f <= kFingerCount; ++f) {
    const double crossing = (board.string_height + o.contact.contact_threshold - pressed_bottom) /
                            (board.string_height + o.hover_height[f - 1] - pressed_bottom);
    press_crossing[f] = minimum_jerk_inverse(1.0 - crossing); // fraction of a press
    lift_crossing[f] = minimum_jerk_inverse(crossing);        // fraction of a lift
  }

  // 4. Fingertip waypoints.
  std::array<FingerPlan, kFingerCount + 1> plan;
  for (int f = 1; f <= kFingerCount; ++f) {
    auto& ps = presses[f];
    auto& path = plan[f].path;
    const double press_cross = press_crossing[f], lift_cross = lift_crossing[f];
    const auto free_at = [&](double t) {
      for (const PressInterval& p : ps)
        if (p.start - o.press_time <= t && t <= p.end + o.lift_time) return false;
      return true;
    };
    for (std::size_t e = 0; e < events.size(); ++e) {
      const double t = events[e].onset;
      if (free_at(t)) path.push_back(Waypoint{t, home(events[e], f)});
    }
    // Press and lift durations of each interval, shortened where presses follow closely.
    std::vector<double> press_time(ps.size(), o.press_time), lift_time(ps.size(), o.lift_time);
    std::vector<bool> held_into_next(ps.size(), false);
    for (std::size_t i = 0; i + 1 < ps.size(); ++i) {
      PressInterval& p = ps[i];
      const PressInterval& nx = ps[i + 1];
      const double gap = nx.start - p.end;
      const bool same_goal = nx.string == p.string && nx.fret == p.fret;
      const double travel = glm::length(pad_contact_point(board, hand, nx.string, nx.fret) -
                                        pad_contact_point(board, hand, p.string, p.fret)) /
                            o.max_fingertip_speed;
      const auto need = [&] {
        return (1 - lift_cross) * lift_time[i] + travel + press_cross * press_time[i + 1];
      };
      // A slide keeps contact into the next note; so does a repeated note with no time to lift.
      if ((p.slides_out && nx.string == p.string) || (same_goal && gap < need())) {
        held_into_next[i] = true;
        continue;
      }
      if (gap < need()) {
        const double k = std::max(
            o.min_motion_time / std::max(o.lift_time, o.press_time),
            (gap - travel) / ((1 - lift_cross) * o.lift_time + press_cross * o.press_time));
        lift_time[i] = std::min(lift_time[i], o.lift_time * k);
        press_time[i + 1] = std::min(press_time[i + 1], o.press_time * k);
        if (gap < need()) p.end = std::max(p.start, nx.start - need()); // lift earlier
      }
    }
    for (std::size_t i = 0; i < ps.size(); ++i) {
      const PressInterval& p = ps[i];
      const Vec3 contact = pad_contact_point(board, hand, p.string, p.fret);
      const Vec3 hover = hover_point(board, hand, o, f, p.string, p.fret);
      if (i == 0 || !held_into_next[i - 1]) {
        path.push_back(Waypoint{p.start - press_cross * press_time[i], hover});
        path.push_back(Waypoint{p.start + (1 - press_cross) * press_time[i], contact});
      }
      if (held_into_next[i]) {
        // Slide over the end of the note (or stay, for a repeated note), arriving at the next
        // note's onset.
        const PressInterval& nx = ps[i + 1];
        const bool same_goal = nx.string == p.string && nx.fret == p.fret;
        const double move = same_goal ? 0.0 : std::min(0.6 * (nx.start - p.start), 0.08);
        path.push_back(Waypoint{nx.start - move, contact});
        path.push_back(Waypoint{nx.start, pad_contact_point(board, hand, nx.string, nx.fret)});
        continue;
      }
      path.push_back(Waypoint{p.end - lift_cross * lift_time[i], contact});
      path.push_back(Waypoint{p.end + (1 - lift_cross) * lift_time[i], hover});
    }
    std::stable_sort(path.begin(), path.end(),
                     [](const Waypoint& a, const Waypoint& b) { return a.time < b.time; });
    // Drop hover waypoints that fall inside a press (they would pull the finger off its goal).
    std::vector<Waypoint> kept;
    for (const Waypoint& w : path) {
      bool inside = false;
      for (const PressInterval& p : ps)
        if (p.start - 1e-9 < w.time && w.time < p.end + 1e-9 &&
            w.position.y > board.pressed_height() + hand.pad_radius + 1e-6)
          inside = true;
      if (!inside) kept.push_back(w);
    }
    path.swap(kept);
  }

  // 5. Wrist path: hold each keyframe, move to the next as planned in step 2.
  std::vector<Waypoint> wrist_path, roll_path; // the roll rides in x of its waypoints
  for (std::size_t e = 0; e < events.size(); ++e) {
    if (e > 0) {
      // A move that begins during earlier small adjustments absorbs them: it starts from where
      // the path is at its start.
      const double start = moves[e].start;
      const Waypoint from{start, sample_path(wrist_path, start)};
      const Waypoint from_roll{start, sample_path(roll_path, start)};
      while (!wrist_path.empty() && wrist_path.back().time >= start) wrist_path.pop_back();
      while (!roll_path.empty() && roll_path.back().time >= start) roll_path.pop_back();
      wrist_path.push_back(from);
      roll_path.push_back(from_roll);
    }
    wrist_path.push_back(Waypoint{moves[e].land, wrist[e].position});
    roll_path.push_back(Waypoint{moves[e].land, Vec3(wrist[e].roll, 0, 0)});
  }
  const auto by_time = [](const Waypoint& a, const Waypoint& b) { return a.time < b.time; };
  std::stable_sort(wrist_path.begin(), wrist_path.end(), by_time);
  std::stable_sort(roll_path.begin(), roll_path.end(), by_time);
  if (wrist_path.empty()) {
    wrist_path.push_back(Waypoint{0.0, wrist_position(base)});
    roll_path.push_back(Waypoint{0.0, Vec3(0.0)});
  }

  // 6. Frames.
  const std::size_t frames = frame_count(score.end_time() + o.tail, o.fps);
  perf.poses.resize(frames);
  // A finger whose segments meet the edge of the neck cannot always be freed by lifting its
  // tip; then the wrist backs away from the board (NeckClearance).
  NeckClearance clearance(o.clear_neck);
  const double band_top = board.string_height + o.contact.contact_threshold;
  const double clear_bottom = band_top + o.hover_clearance_margin;
  const WristDrift drift(o.seed, o.drift_amplitude);
  for (std::size_t k = 0; k < frames; ++k) {
    const double t = static_cast<double>(k) / o.fps;
    const WristPose w{sample_path(wrist_path, t) + drift.at(t), sample_path(roll_path, t).x};
    std::array<Vec3, kFingerCount + 1> targets{};
    std::array<double, kFingerCount + 1> lift{}; // height above the finger's own hover height
    for (int f = 1; f <= kFingerCount; ++f) {
      // A score with no fretted notes: the fingers hover at position 4, over the middle strings.
      targets[f] = plan[f].path.empty() ? hover_point(board, hand, o, f, 3, 3 + f)
                                        : sample_path(plan[f].path, t);
      lift[f] = targets[f].y - (board.string_height + o.hover_height[f - 1] + hand.pad_radius);
    }
    for (int f = 1; f <= kFingerCount; ++f) {
      if (targets[f].y - hand.pad_radius <= band_top) continue; // pressing or about to
      double follow = 0;
      int neighbours = 0;
      for (int n : {f - 1, f + 1})
        if (n >= 1 && n <= kFingerCount) follow += lift[n], ++neighbours;
      targets[f].y = std::max(targets[f].y + o.finger_coupling * follow / neighbours,
                              clear_bottom + hand.pad_radius);
    }
    Pose p{};
    clearance.clear([&](const Vec3& offset) {
      p = with_wrist(base, WristPose{w.position + offset, w.roll});
      double deepest = 0;
      for (int f = 1; f <= kFingerCount; ++f) {
        const Vec3& target = targets[f];
        deepest = std::max(deepest, place_fingertip(hand, board, limits, p, f, target));
        keep_clear_of_strings(hand, board, limits, p, f, target, o.contact.contact_threshold,
                              clear_bottom);
      }
      return deepest;
    });
    clamp_pose(p, limits);
    perf.poses[k] = p;
  }
  return perf;
}

} // namespace frethand
