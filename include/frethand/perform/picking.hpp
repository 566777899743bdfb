// Procedural picking (right) hand: plucks every plucked note of a Score (eval/pluck.hpp) with a
// plectrum or the fingers, in the style of the fretting teacher (procedural.hpp): planned once,
// then any frame computed on its own without allocation (PickingHand::frame).
//
//   plan       notes -> strokes: one picking element (plectrum, thumb, index, middle, ring) sweeps
//              one or more strings, each crossed at its time
//                pick     single notes alternate, down (towards string 1) on the strong
//                         subdivision; chords strum their strings in order over a spread of
//                         10-40 ms by tempo, centred on the onset (at most 1.2 frames, so every
//                         string sounds within a frame of its note)
//                fingers  the thumb takes the bass strings (the lower half), ring, middle and
//                         index the others from the highest; a repeated treble note alternates
//                         index and middle; a busy finger hands its note to a free one
//                auto     fingers when a track has independent voices or a sustained bass under
//                         moving treble notes, else pick
//   motion     per element and stroke: prepare (descend beside the first string, minimum jerk),
//              sweep through the strings at a steady speed below their tops (eased in and out
//              from rest), follow through, lift; between strokes the element moves above the
//              strings, or stays low when it plucks the same string back the other way
//   pose       pick: a fixed grip (the plectrum between the thumb's pad and the side of the index),
//              the wrist carries the tip along its path; fingers: the wrist rests over the
//              strings, each fingertip follows its path by the two-bone IK of ik.hpp, the thumb
//              by solve_thumb_ik; then clamp_pose with picking_hand_limits
//   forearm    from the wrist back over the lower bout's edge to the elbow (place_forearm): it
//              crosses the edge where the wrist's ray meets the body's forearm rest
#pragma once

#include <frethand/core/frames.hpp>
#include <frethand/core/guitar_body.hpp>
#include <frethand/core/picking_hand.hpp>
#include <frethand/eval/pluck.hpp>
#include <frethand/perform/ik.hpp>
#include <frethand/perform/procedural.hpp>
#include <frethand/plan/played_order.hpp>
#include <frethand/plan/score.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string_view>
#include <vector>

namespace frethand {

enum class PickingMode { pick = 0, fingers, automatic };

inline const char* picking_mode_name(PickingMode m) {
  return m == PickingMode::pick ? "pick" : m == PickingMode::fingers ? "fingers" : "auto";
}
// "pick", "fingers" or "auto"; false (out unchanged) for anything else.
inline bool parse_picking_mode(std::string_view text, PickingMode& out) {
  for (PickingMode m : {PickingMode::pick, PickingMode::fingers, PickingMode::automatic})
    if (text == picking_mode_name(m)) {
      out = m;
      return true;
    }
  return false;
}

// Picking elements.
enum PickingElement : int {
  plectrum_element = 0,
  thumb_element,
  index_element,
  middle_element,
  ring_element,
  kPickingElementCount
};

struct PickingOptions {
  PickingMode mode = PickingMode::automatic;
  double fps = 60.0;
  // Where along the picking zone (0: the end of the fretboard, 1: before the bridge) each plays.
  double pick_position = 0.55;
  double finger_position = 0.5;
  double pick_depth = 0.002;  // plectrum tip below the string top through the strings
  double pad_depth = 0.0025;  // fingertip pad bottom below the string top
  double approach = 0.004;    // the stroke starts this far before its first string
  double follow = 0.0045;     // and ends this far past its last
  double stroke_speed = 0.45; // m/s through a single string
  double hover = 0.004;       // element bottom above the string tops between strokes
  double motion_time = 0.04;  // prepare and lift take this long, less when notes come faster
  // Strum spread: this share of a sixteenth note, within [min, max] and at most 1.2 frames.
  double strum_share = 0.3, min_strum_spread = 0.010, max_strum_spread = 0.040;
  double thumb_strum_step = 0.008; // the thumb across several bass strings, per string
  double strum_window = 0.06;      // each note of a written strum follows the last within this
  double tail = 0.5;               // rendered after the last note ends
  Plectrum plectrum;
  GuitarBody body;
};

// One stroke of one element, in the fretboard frame at the element's z: it crosses its strings'
// planes one after another at their times, steadily between them.
struct Stroke {
  int element = plectrum_element;
  int direction = -1; // +1 towards the lowest string (+x), -1 towards string 1
  int crossings = 0;
  std::array<double, kMaxStrings> cross_x{}, cross_t{}; // in crossing order
  double speed_in = 0, speed_out = 0; // |dx/dt| at the first and the last crossing
  double x_start = 0, x_end = 0;      // where it starts (at rest) and ends (at rest)
  double t_start = 0, t_end = 0;      // when
  double prepare = 0, lift = 0;       // descent before t_start, rise after t_end
  bool low_into_next = false;         // the next stroke starts where this one ends, low
  // Strings between the first and the last that the stroke does not play (bit s): the sweep
  // hops over them, its bottom above their tops where it passes their planes.
  std::uint32_t skipped = 0;

  double x_first() const { return cross_x[0]; }
  double x_last() const { return cross_x[static_cast<std::size_t>(crossings - 1)]; }
  double t_first() const { return cross_t[0]; }
  double t_last() const { return cross_t[static_cast<std::size_t>(crossings - 1)]; }
};

struct PickingPlan {
  PickingMode mode = PickingMode::pick; // as resolved
  std::array<std::vector<Stroke>, kPickingElementCount> strokes;
  // Per element, the strings (bit s) a written right-hand finger gives it: the fingers' wrist
  // reaches them too.
  std::array<std::uint32_t, kPickingElementCount> written_strings{};
};

namespace detail {

// The quarter-note subdivision a note sits on, from the time since the previous note.
inline double picking_subdivision(double quarters_since_previous) {
  for (double u : {1.0, 0.5, 0.25})
    if (quarters_since_previous >= 0.95 * u) return u;
  return 0.125;
}

inline double tempo_at(const Score& score, double t) {
  double bpm = score.initial_bpm();
  for (const TempoChange& c : score.tempo_map)
    if (c.time <= t + 1e-9) bpm = c.bpm;
  return bpm > 0 ? bpm : 120.0;
}

// Fingers when a track has independent voices, or a bass note (lower half of the strings) is
// still sounding at a fifth or more of the treble onsets that come after it.
inline bool wants_fingers(const Score& score, const std::vector<bool>& plucked) {
  std::vector<std::pair<int, int>> voices; // (track, voice) pairs with plucked notes
  int treble = 0, over_bass = 0;
  double bass_end = -1, bass_onset = 0; // the longest-sounding bass note so far
  const int half = score.string_count() / 2;
  for (std::size_t i = 0; i < score.notes.size(); ++i) {
    if (!plucked[i]) continue;
    const Note& n = score.notes[i];
    if (n.right_finger) return true; // the file writes the fingers
    const auto v = std::make_pair(n.track, n.voice);
    if (std::find(voices.begin(), voices.end(), v) == voices.end()) voices.push_back(v);
    if (n.string > half) {
      if (n.onset + n.duration > bass_end) bass_end = n.onset + n.duration, bass_onset = n.onset;
    } else {
      ++treble;
      over_bass += bass_end > n.onset + 1e-3 && bass_onset < n.onset - 1e-3;
    }
  }
  for (std::size_t a = 0; a < voices.size(); ++a)
    for (std::size_t b = a + 1; b < voices.size(); ++b)
      if (voices[a].first == voices[b].first) return true;
  return treble > 0 && over_bass * 5 >= treble;
}

// The element that plays a written right-hand finger (0 p .. 4 c); the little finger's notes go
// to the ring, as the hand has no little-finger stroke.
inline int right_finger_element(int finger) {
  return finger <= 0 ? thumb_element : std::min(thumb_element + finger, int(ring_element));
}

} // namespace detail

// The strokes that pluck `score` (sorted by onset) in `mode`.
inline PickingPlan plan_picking(const Score& score, const Fretboard& board, const PickingOptions& o,
                                const std::array<double, kPickingElementCount>& element_z) {
  PickingPlan plan;
  const std::vector<bool> plucked = plucked_notes(score);
  plan.mode = o.mode != PickingMode::automatic        ? o.mode
              : detail::wants_fingers(score, plucked) ? PickingMode::fingers
                                                      : PickingMode::pick;
  // Events: the plucked strings of a chord (onsets 1 ms apart at most) or of a written strum
  // (each note within `strum_window` of the one before, one string after another in one
  // direction), each
  // string once, with its onset.
  struct Event {
    double onset;
    std::array<double, kMaxStrings + 1> time; // < 0: not played
    int direction = 0;                        // of a written strum, 0 while a chord
    int lowest = 0, highest = 0;              // string numbers so far
    double latest = 0;                        // the latest onset so far
    // Written marks: the stroke (of any of its notes) and each string's element (-1: none).
    PickStroke stroke = PickStroke::none;
    std::array<int, kMaxStrings + 1> element;
  };
  std::vector<Event> events;
  for (std::size_t i = 0; i < score.notes.size(); ++i) {
    const Note& n = score.notes[i];
    if (!plucked[i] || n.string > kMaxStrings) continue;
    bool joins = false;
    if (!events.empty()) {
      Event& e = events.back();
      const bool chord = n.onset - e.onset <= 1e-3;
      if (chord && e.time[n.string] >= 0) continue; // the same string twice: one pluck
      const int way = n.string < e.lowest ? -1 : n.string > e.highest ? 1 : 0;
      joins = e.time[n.string] < 0 && (chord || (n.onset - e.latest <= o.strum_window && way != 0 &&
                                                 (e.direction == 0 || e.direction == way)));
      if (joins && !chord) e.direction = way;
    }
    if (!joins) {
      Event e{n.onset, {}, 0, n.string, n.string, n.onset, PickStroke::none, {}};
      e.time.fill(-1.0);
      e.element.fill(-1);
      events.push_back(e);
    }
    Event& e = events.back();
    e.time[n.string] = n.onset;
    if (n.pick_stroke != PickStroke::none) e.stroke = n.pick_stroke;
    if (n.right_finger) {
      e.element[n.string] = detail::right_finger_element(*n.right_finger);
      plan.written_strings[e.element[n.string]] |= 1u << n.string;
    }
    e.latest = n.onset;
    e.lowest = std::min(e.lowest, n.string), e.highest = std::max(e.highest, n.string);
  }
  const int strings = std::min(board.string_count(), kMaxStrings);
  const double frame = 1.0 / o.fps;
  // A strum's outer strings within 0.6 frames of the onset: sampled at the frames, a crossing
  // reads up to half a follow-through late, and the metric matches within one frame.
  constexpr double max_spread_frames = 1.2;
  // A stroke of `element` through `played` (strings in crossing order) at `times` (< 0: a chord's,
  // spread evenly over `spread` round `onset`).
  const auto add = [&](int element, int direction, const std::vector<int>& played, const Event& e,
                       double spread) {
    Stroke s;
    s.element = element;
    s.direction = direction;
    const int first = played.front(), last = played.back();
    const int span = std::abs(last - first);
    for (int k = std::min(first, last) + 1; k < std::max(first, last); ++k)
      if (std::find(played.begin(), played.end(), k) == played.end()) s.skipped |= 1u << k;
    const bool chord = e.direction == 0;
    double previous = -1e300;
    for (int string : played) {
      const auto k = static_cast<std::size_t>(s.crossings++);
      s.cross_x[k] = board.string_x(string, element_z[element]);
      const double along = span > 0 ? double(std::abs(string - first)) / span : 0.5;
      double t = chord ? e.onset + spread * (along - 0.5) : e.time[string];
      if (t <= previous) t = previous + 1e-3; // strictly in order
      s.cross_t[k] = previous = t;
    }
    plan.strokes[element].push_back(s);
  };
  // One element through `played` (any order) in `direction`, a string every thumb_strum_step.
  const auto sweep = [&](int element, int direction, std::vector<int> played, const Event& e) {
    std::sort(played.begin(), played.end());
    if (direction < 0) std::reverse(played.begin(), played.end());
    add(element, direction, played, e,
        std::min(o.thumb_strum_step * double(played.size() - 1), max_spread_frames * frame));
  };
  int previous_direction = 1;
  double previous_quarter = -1e9;
  // Fingers: the last treble single note (string, finger, onset) and each finger's last onset.
  int last_treble_string = 0, last_treble_finger = index_element;
  double last_treble_onset = -1e9;
  std::array<double, kPickingElementCount> last_onset;
  last_onset.fill(-1e9);
  for (const Event& e : events) {
    std::vector<int> set; // strings, lowest pitch first (highest number)
    for (int s = strings; s >= 1; --s)
      if (e.time[s] >= 0) set.push_back(s);
    if (set.empty()) continue;
    const double sixteenth = 15.0 / detail::tempo_at(score, e.onset);
    const double chord_spread =
        std::min(std::clamp(o.strum_share * sixteenth, o.min_strum_spread, o.max_strum_spread),
                 max_spread_frames * frame);
    if (plan.mode == PickingMode::pick) {
      const double q = detail::written_quarter(score.tempo_map, e.onset);
      const double u = detail::picking_subdivision(q - previous_quarter);
      const double index = q / u;
      int direction = -previous_direction;
      if (e.direction != 0)
        direction = e.direction; // a written strum goes its own way
      else if (e.stroke != PickStroke::none)
        direction = e.stroke == PickStroke::down ? -1 : 1;
      else if (u >= 1.0)
        direction = -1;
      else if (std::abs(index - std::round(index)) < 0.1)
        direction = static_cast<long long>(std::llround(index)) % 2 == 0 ? -1 : 1;
      previous_direction = direction;
      previous_quarter = q;
      // A written m, a or c: that finger plucks the string (hybrid picking); p and i hold the
      // plectrum.
      std::vector<int> free_fingers = {middle_element, ring_element};
      for (int element : {middle_element, ring_element}) {
        std::vector<int> own;
        for (int string : set)
          if (e.element[string] == element) own.push_back(string);
        if (own.empty()) continue;
        sweep(element, 1, own, e);
        free_fingers.erase(std::find(free_fingers.begin(), free_fingers.end(), element));
        set.erase(std::remove_if(set.begin(), set.end(),
                                 [&](int string) { return e.element[string] == element; }),
                  set.end());
      }
      if (set.empty()) continue;
      // Hybrid picking: a chord with a gap gives the strings above its lowest run to the middle
      // and ring fingers (one each), which the plectrum could not skip.
      std::size_t run = 1;
      while (run < set.size() && set[run] == set[run - 1] - 1) ++run;
      if (run < set.size() && set.size() - run <= free_fingers.size()) {
        for (std::size_t k = run; k < set.size(); ++k)
          add(free_fingers[k - run], 1, {set[k]}, e, 0.0);
        set.resize(run);
      }
      // A down stroke crosses the lowest-pitched string first.
      if (direction > 0) std::reverse(set.begin(), set.end());
      add(plectrum_element, direction, set, e, set.size() > 1 ? chord_spread : 0.0);
      continue;
    }
    // Fingers: a written finger plucks its strings; of the others, the bass (lower half) goes
    // to the thumb, the rest from the highest to the free ones of ring, middle, index.
    const int half = strings / 2;
    const int written_way = e.stroke == PickStroke::none   ? 0
                            : e.stroke == PickStroke::down ? -1
                                                           : 1;
    std::array<std::vector<int>, kPickingElementCount> own;
    std::vector<int> thumb, treble; // treble: highest first
    for (int s : set)
      (e.element[s] >= 0 ? own[e.element[s]] : s > half ? thumb : treble).push_back(s);
    std::vector<int> free_fingers; // highest string's first
    for (int f : {ring_element, middle_element, index_element})
      if (own[f].empty()) free_fingers.push_back(f);
    const std::size_t fingers_left = free_fingers.size();
    std::reverse(treble.begin(), treble.end());
    while (treble.size() > fingers_left) {
      thumb.push_back(treble.back()); // the lowest treble strings join the thumb
      treble.pop_back();
    }
    std::sort(thumb.begin(), thumb.end(), std::greater<int>());
    // A gap in the thumb's strings: the strings above its lowest run go to free fingers.
    std::size_t run = 1;
    while (run < thumb.size() && thumb[run] == thumb[run - 1] - 1) ++run;
    if (run < thumb.size() && treble.size() + thumb.size() - run <= fingers_left) {
      treble.insert(treble.end(), thumb.begin() + static_cast<std::ptrdiff_t>(run), thumb.end());
      std::sort(treble.begin(), treble.end());
      thumb.resize(run);
    }
    thumb.insert(thumb.end(), own[thumb_element].begin(), own[thumb_element].end());
    if (!thumb.empty()) {
      // The thumb sweeps down, or up where a written strum or stroke goes up.
      sweep(thumb_element, e.direction > 0 || (e.direction == 0 && written_way > 0) ? 1 : -1, thumb,
            e);
      last_onset[thumb_element] = e.onset;
    }
    // Written fingers: towards the palm (+x) unless a stroke is written.
    for (int f : {index_element, middle_element, ring_element})
      if (!own[f].empty()) {
        sweep(f, written_way != 0 ? written_way : 1, own[f], e);
        last_onset[f] = e.onset;
      }
    const auto busy = [&](int f) { return e.onset - last_onset[f] < 0.09; };
    std::vector<int> fingers;
    if (treble.size() == 1) {
      const int s = treble.front();
      int f = s == 1 ? ring_element : s == 2 ? middle_element : index_element;
      if (s == last_treble_string && e.onset - last_treble_onset < 0.5)
        f = last_treble_finger == index_element ? middle_element : index_element;
      const auto usable = [&](int g) { return own[g].empty(); };
      for (int alt : {index_element, middle_element, ring_element})
        if ((busy(f) || !usable(f)) && !busy(alt) && usable(alt)) f = alt;
      if (!usable(f)) f = free_fingers.back();
      fingers.push_back(f);
      last_treble_string = s, last_treble_finger = f, last_treble_onset = e.onset;
    } else {
      // Two or three: the lowest free fingers, the highest string to the highest finger.
      fingers.assign(free_fingers.end() - static_cast<std::ptrdiff_t>(treble.size()),
                     free_fingers.end());
    }
    for (std::size_t k = 0; k < fingers.size(); ++k) {
      add(fingers[k], 1, {treble[k]}, e, 0.0);
      last_onset[fingers[k]] = e.onset;
    }
  }
  // Timing: speed, where each stroke starts and ends at rest, prepare and lift. The frames begin
  // at time 0, so a stroke that would cross earlier than half a frame crosses then (a sweep
  // within a quarter frame more).
  for (int el = 0; el < kPickingElementCount; ++el) {
    auto& list = plan.strokes[el];
    for (Stroke& s : list)
      if (s.t_first() < 0.5 * frame) {
        const double first = s.t_first(), span = s.t_last() - first;
        const double squeeze = span > 0.25 * frame ? 0.25 * frame / span : 1.0;
        for (int k = 0; k < s.crossings; ++k)
          s.cross_t[k] = 0.5 * frame + (s.cross_t[k] - first) * squeeze;
      }
    for (std::size_t k = 0; k < list.size(); ++k) {
      Stroke& s = list[k];
      const double room = std::min(k > 0 ? s.t_first() - list[k - 1].t_last() : 1.0,
                                   k + 1 < list.size() ? list[k + 1].t_first() - s.t_last() : 1.0);
      // Fast enough that approach and follow-through take under half the room to a neighbour,
      // and as fast as the sweep between its crossings.
      const double single =
          std::max(o.stroke_speed, 2.0 * (o.approach + o.follow) / std::max(0.45 * room, 1e-3));
      const auto segment_speed = [&](int i) {
        return std::abs(s.cross_x[i + 1] - s.cross_x[i]) / (s.cross_t[i + 1] - s.cross_t[i]);
      };
      s.speed_in = s.crossings > 1 ? std::max(single, segment_speed(0)) : single;
      s.speed_out = s.crossings > 1 ? std::max(single, segment_speed(s.crossings - 2)) : single;
      // Past an outer string a fast sweep eases in and out over at least a frame (nothing to
      // cross there).
      const auto outer = [&](double x) {
        return std::abs(x - board.string_x(1, element_z[el])) < 1e-9 ||
               std::abs(x - board.string_x(board.string_count(), element_z[el])) < 1e-9;
      };
      // Between two strings a fingertip's stroke starts and ends under half a spacing from its
      // string (its pad is wide).
      const bool sweep = s.crossings > 1;
      const double inside =
          el == plectrum_element ? 1.0 : 0.4 * board.string_spacing(element_z[el]);
      const double in = outer(s.x_first()) && sweep ? std::max(o.approach, 0.5 * s.speed_in * frame)
                                                    : std::min(o.approach, inside);
      const double out = outer(s.x_last()) && sweep ? std::max(o.follow, 0.5 * s.speed_out * frame)
                                                    : std::min(o.follow, inside);
      s.x_start = s.x_first() - s.direction * in;
      s.x_end = s.x_last() + s.direction * out;
      s.t_start = s.t_first() - 2.0 * in / s.speed_in;
      s.t_end = s.t_last() + 2.0 * out / s.speed_out;
    }
    for (std::size_t k = 0; k + 1 < list.size(); ++k) {
      Stroke& s = list[k];
      const Stroke& n = list[k + 1];
      const double gap = n.t_start - s.t_end;
      // The plectrum plucking the same string back the other way: the follow-through ends where
      // the next approach starts, and it stays below the string tops (a fingertip's pad is too
      // wide to rest between two strings).
      s.low_into_next = el == plectrum_element && n.direction == -s.direction &&
                        std::abs(n.x_first() - s.x_last()) < 1e-9 &&
                        std::abs(n.x_start - s.x_end) < 1e-9 && gap < 0.25;
      if (!s.low_into_next) s.lift = std::clamp(gap / 3, 0.0, o.motion_time);
    }
    for (std::size_t k = 0; k < list.size(); ++k) {
      Stroke& s = list[k];
      const bool held = k > 0 && list[k - 1].low_into_next;
      const double gap = k > 0 ? s.t_start - list[k - 1].t_end : 1.0;
      s.prepare = held ? 0.0 : std::clamp(gap / 3, 0.0, o.motion_time);
      if (k + 1 == list.size()) s.lift = o.motion_time;
    }
  }
  return plan;
}

// An element's point at time t: its strokes' paths (fretboard frame, the element's z; y is the
// element's centre: `low` through the strings, `high` between strokes).
inline Vec3 stroke_path_point(const Fretboard& board, const std::vector<Stroke>& list, double t,
                              double z, double low, double high, double rest_x) {
  if (list.empty()) return Vec3(rest_x, high, z);
  // The last stroke that began preparing at or before t.
  const auto next = std::upper_bound(list.begin(), list.end(), t, [](double v, const Stroke& s) {
    return v < s.t_start - s.prepare;
  });
  if (next == list.begin()) return Vec3(list.front().x_start, high, z);
  const Stroke& s = *(next - 1);
  if (t < s.t_start) {
    const double u = s.prepare > 0 ? (t - (s.t_start - s.prepare)) / s.prepare : 1.0;
    return Vec3(s.x_start, high + (low - high) * minimum_jerk(u), z);
  }
  if (t <= s.t_end) {
    double x;
    if (t < s.t_first()) { // from rest to speed, evenly accelerated
      const double span = s.t_first() - s.t_start, tau = t - s.t_start;
      x = s.x_start + s.direction * s.speed_in * tau * tau / (2 * span);
    } else if (t <= s.t_last()) {
      int i = 0;
      while (i + 2 < s.crossings && t > s.cross_t[i + 1]) ++i;
      const double span = s.crossings > 1 ? s.cross_t[i + 1] - s.cross_t[i] : 0.0;
      x = span > 0 ? s.cross_x[i] + (s.cross_x[i + 1] - s.cross_x[i]) * (t - s.cross_t[i]) / span
                   : s.cross_x[i];
      // Over a skipped string: a smooth hop (raised cosine over a half spacing either side).
      double hop = 0;
      const double half_spacing = 0.5 * board.string_spacing(z);
      for (int k = 1; s.skipped >> k; ++k)
        if ((s.skipped >> k) & 1u) {
          const double d = std::abs(x - board.string_x(k, z)) / half_spacing;
          if (d < 1) hop = std::max(hop, 0.5 * (1 + std::cos(kPi * d)));
        }
      return Vec3(x, low + (high - low) * hop, z);
    } else { // from speed to rest
      const double span = s.t_end - s.t_last(), tau = t - s.t_last();
      x = s.x_last() + s.direction * s.speed_out * (tau - tau * tau / (2 * span));
    }
    return Vec3(x, low, z);
  }
  if (s.low_into_next) return Vec3(s.x_end, low, z);
  if (t < s.t_end + s.lift)
    return Vec3(s.x_end, low + (high - low) * minimum_jerk((t - s.t_end) / s.lift), z);
  if (next == list.end()) return Vec3(s.x_end, high, z);
  // Above the strings to where the next stroke prepares.
  const double from = s.t_end + s.lift, to = next->t_start - next->prepare;
  const double u = to > from ? (t - from) / (to - from) : 1.0;
  return Vec3(s.x_end + (next->x_start - s.x_end) * minimum_jerk(u), high, z);
}

// The picking hand of one score: planned at construction, any frame on demand (no allocation).
class PickingHand {
public:
  PickingHand(const Score& score, const Fretboard& board, const HandSkeleton& hand,
              const PickingOptions& options = {})
      : board_(board), hand_(hand), o_(options), limits_(picking_hand_limits(board)),
        forearm_rest_(board, o_.body) {
    const double zone0 = o_.body.picking_zone_start(board), zone1 = o_.body.picking_zone_end(board);
    const double pick_z = zone0 + o_.pick_position * (zone1 - zone0);
    const double finger_z = zone0 + o_.finger_position * (zone1 - zone0);
    // Fingers hang from their knuckles (hand z, towards the thumb, runs towards the nut).
    const HandSkeleton& s = hand;
    z_[plectrum_element] = pick_z;
    z_[thumb_element] = finger_z - 0.055 * s.hand_length / 0.193;
    for (int f = 1; f <= 3; ++f) z_[thumb_element + f] = finger_z - s.mcp_offset[f - 1].z;
    PickingOptions resolved = o_;
    plan_ = plan_picking(score, board, resolved, z_);
    frames_ = ::frethand::frame_count(score.end_time() + o_.tail, o_.fps);
    const double top = board.string_height;
    for (int e = thumb_element; e <= ring_element; ++e) {
      low_[e] = top - o_.pad_depth + s.pad_radius;
      high_[e] = top + o_.hover + s.pad_radius;
    }
    if (plan_.mode == PickingMode::pick) {
      low_[plectrum_element] = top - o_.pick_depth;
      high_[plectrum_element] = top + o_.hover;
      hybrid_ = !plan_.strokes[middle_element].empty() || !plan_.strokes[ring_element].empty();
      place_grip();
      if (hybrid_) plan_ = plan_picking(score, board, resolved, z_); // at the fingers' z

    } else {
      place_fingers_wrist();
    }
    base_wrist_ = wrist_frame(base_);
    if (plan_.mode != PickingMode::pick) fill_reach_tables();
  }

  // Plans `score` again with the hand as it was set up (its mode, grip or wrist, reach tables):
  // the live picking hand's window of notes (live_picking.hpp). A chord that needs the middle or
  // ring finger beside the plectrum turns hybrid picking on, as the constructor would have.
  void replan(const Score& score) {
    plan_ = plan_for(score);
    if (plan_.mode == PickingMode::pick && !hybrid_ &&
        (!plan_.strokes[middle_element].empty() || !plan_.strokes[ring_element].empty())) {
      hybrid_ = true;
      place_grip();
      plan_ = plan_for(score);
    }
    frames_ = ::frethand::frame_count(score.end_time() + o_.tail, o_.fps);
  }
  // The strokes replan(score) would play, the hand left as it is.
  PickingPlan plan_for(const Score& score) const {
    PickingOptions kept = o_;
    kept.mode = plan_.mode;
    return plan_picking(score, board_, kept, z_);
  }

  PickingMode mode() const { return plan_.mode; }
  const PickingPlan& plan() const { return plan_; }
  std::size_t frame_count() const { return frames_; }
  const JointLimits& limits() const { return limits_; }

  // An element's planned point at time t (fretboard frame).
  Vec3 element_target(int element, double t) const {
    const double rest_x = board_.string_x(element == thumb_element ? 5 : 2, z_[element]);
    return stroke_path_point(board_, plan_.strokes[element], t, z_[element], low_[element],
                             high_[element], rest_x);
  }

  // Frame k: the pose (picking frame, hand.hpp's layout) and what the pluck metric reads.
  void frame(std::size_t k, Pose& pose, RightHandFrame* out = nullptr) const {
    const double t = static_cast<double>(k) / o_.fps;
    pose = base_;
    if (plan_.mode == PickingMode::pick) {
      const Vec3 tip = to_picking_frame(element_target(plectrum_element, t));
      set_wrist(pose, tip - rotation_ * tip_in_hand_);
      if (hybrid_) {
        const WristFrame wrist = wrist_frame(pose);
        for (int f = 2; f <= 3; ++f)
          solve_finger_ik(hand_, limits_, wrist, pose, f,
                          to_picking_frame(element_target(thumb_element + f, t)), 1e-4,
                          IkSearch::closest);
      }
    } else {
      // The wrist rests (its frame is the base pose's). A finger's solve starts from its reach
      // table's nearest solution: a target out of reach refines that one start, near the
      // answer, instead of searching the whole limit box.
      for (int f = 1; f <= 3; ++f) {
        const Vec3 target = element_target(thumb_element + f, t);
        const std::array<double, 3>& q = reach_[f - 1].nearest(target.x, target.y);
        pose[pose_index::mcp(f) + 1] = q[0];
        pose[pose_index::mcp(f) + 2] = q[1];
        pose[pose_index::pip(f)] = q[2];
        solve_finger_ik(hand_, limits_, base_wrist_, pose, f, to_picking_frame(target), 1e-4,
                        IkSearch::local);
      }
      solve_thumb_ik(hand_, pose, to_picking_frame(element_target(thumb_element, t)), 0.8, 20);
    }
    clamp_pose(pose, limits_);
    if (out) fill(pose, *out);
  }

  // What the metric reads of a pose of this hand.
  void fill(const Pose& pose, RightHandFrame& out) const {
    const HandFrames f = picking_hand_frames(hand_, pose);
    out.joint = f.position;
    const ForearmPlacement forearm = place_forearm(forearm_rest_, f.position[wrist]);
    out.has_forearm = true;
    out.forearm_contact = forearm.contact;
    out.forearm_elbow = forearm.elbow;
    out.has_plectrum = plan_.mode == PickingMode::pick;
    if (out.has_plectrum) {
      const Mat3 r = euler_to_matrix(euler_at(pose, pose_index::wrist_rotation));
      const Vec3 w = wrist_position(pose);
      out.plectrum_grip = from_picking_frame(w + r * grip_in_hand_);
      out.plectrum_tip = from_picking_frame(w + r * tip_in_hand_);
      out.elements = 1;
      out.element[0] = out.plectrum_tip;
      out.radius[0] = 0.0;
      out.element_joint[0] = -1;
      if (hybrid_)
        for (Joint tip : {middle_tip, ring_tip}) {
          out.element[out.elements] = f.position[tip];
          out.radius[out.elements] = hand_.pad_radius;
          out.element_joint[out.elements++] = tip;
        }
      return;
    }
    out.elements = 4;
    constexpr Joint tips[4] = {thumb_tip, index_tip, middle_tip, ring_tip};
    for (int e = 0; e < 4; ++e) {
      out.element[e] = f.position[tips[e]];
      out.radius[e] = hand_.pad_radius;
      out.element_joint[e] = tips[e];
    }
  }

  // Thumb pad to the plectrum's face (pick mode), metres: how well the grip holds.
  double grip_error() const { return grip_error_; }

private:
  // A finger's IK solutions over its element's plane (x across the strings, y from below its
  // low to above its high, fretboard frame): abduction, flexion and PIP, solved once by the
  // closest search from the base pose.
  struct ReachTable {
    double x0 = 0, y0 = 0, step_x = 0.002, step_y = 0.0025;
    int nx = 0, ny = 0;
    std::vector<std::array<double, 3>> q;
    const std::array<double, 3>& nearest(double x, double y) const {
      const auto index = [](double v, double from, double step, int n) {
        return std::clamp(static_cast<int>(std::lround((v - from) / step)), 0, n - 1);
      };
      return q[static_cast<std::size_t>(index(y, y0, step_y, ny) * nx + index(x, x0, step_x, nx))];
    }
  };
  void fill_reach_tables() {
    const double margin = 0.012; // past the outer strings: approach and follow-through
    for (int f = 1; f <= 3; ++f) {
      const double z = z_[thumb_element + f];
      const double x1 = board_.string_x(1, z), xn = board_.string_x(board_.string_count(), z);
      ReachTable& r = reach_[static_cast<std::size_t>(f - 1)];
      r.x0 = std::min(x1, xn) - margin;
      r.y0 = low_[thumb_element + f] - r.step_y;
      r.nx = static_cast<int>(std::ceil((std::abs(xn - x1) + 2 * margin) / r.step_x)) + 1;
      r.ny = static_cast<int>(
                 std::ceil((high_[thumb_element + f] - low_[thumb_element + f]) / r.step_y)) +
             3;
      r.q.resize(static_cast<std::size_t>(r.nx * r.ny));
      for (int j = 0; j < r.ny; ++j)
        for (int i = 0; i < r.nx; ++i) {
          Pose p = base_;
          solve_finger_ik(hand_, limits_, base_wrist_, p, f,
                          to_picking_frame(Vec3(r.x0 + i * r.step_x, r.y0 + j * r.step_y, z)));
          r.q[static_cast<std::size_t>(j * r.nx + i)] = {
              p[pose_index::mcp(f) + 1], p[pose_index::mcp(f) + 2], p[pose_index::pip(f)]};
        }
    }
  }

  void set_wrist(Pose& p, const Vec3& w) const {
    for (int i = 0; i < 3; ++i) p[pose_index::wrist_position + i] = w[i];
  }
  // A finger's MCP flexion, PIP and DIP.
  static void curl(Pose& p, int finger, const double* angles) {
    p[pose_index::mcp(finger) + 2] = angles[0];
    p[pose_index::pip(finger)] = angles[1];
    p[pose_index::dip(finger)] = angles[2];
  }
  // The pose with its wrist at the origin, unrotated: FK then gives hand-frame points.
  static Pose in_hand_frame(Pose p) {
    for (int i = 0; i < 6; ++i) p[pose_index::wrist_position + i] = 0;
    return p;
  }
  void set_rotation(const Mat3& r) {
    rotation_ = r;
    const Vec3 e = matrix_to_euler(r);
    for (int i = 0; i < 3; ++i) base_[pose_index::wrist_rotation + i] = e[i];
  }

  // Pick: the hand's distal axis across the strings towards string 1 and a little towards the
  // nut, the palm towards the strings, the thumb above the index; index curled, the other
  // fingers folded; the thumb's pad on the plectrum's far face.
  void place_grip() {
    base_ = Pose{};
    // Turned about the vertical from pointing at the nut towards string 1: the wrist then lies
    // over the bass side, the hand near in line with the forearm that comes to it across the
    // lower bout's bass-side edge. With hybrid picking less, so that the middle and ring fingers
    // still reach across the strings.
    const double turn = hybrid_ ? 60 : 80; // degrees
    set_rotation(axis_rotation(1, -deg(turn)) * Mat3(Vec3(0, 0, 1), Vec3(0, -1, 0), Vec3(1, 0, 0)));
    const double index[3] = {deg(45), deg(60), deg(40)}, folded[3] = {deg(75), deg(95), deg(65)};
    for (int f = 1; f <= kFingerCount; ++f) curl(base_, f, f == 1 ? index : folded);
    Pose local = in_hand_frame(base_);
    const Vec3 pad = fingertip_position(hand_, local, 1);
    const double half = 0.5 * o_.plectrum.thickness;
    const Vec3 across(0, 0, 1); // hand z: the index's radial side, towards the thumb
    grip_in_hand_ = pad + across * (hand_.pad_radius + half);
    // The tip points down at the strings: world -y, in the hand frame.
    tip_in_hand_ =
        grip_in_hand_ + glm::transpose(rotation_) * Vec3(0, -1, 0) * o_.plectrum.tip_reach;
    local[pose_index::thumb_base + 0] = 0;
    grip_error_ =
        solve_thumb_ik(hand_, local, grip_in_hand_ + across * (hand_.pad_radius + half), 0.8, 60);
    for (int i : {pose_index::thumb_base, pose_index::thumb_base + 1, pose_index::thumb_base + 2,
                  pose_index::thumb_pip, pose_index::thumb_dip})
      base_[i] = local[i];
    if (!hybrid_) return;
    // Hybrid picking: middle and ring relaxed, plucking where their tips then hang (their z, with
    // the plectrum's tip at the strings).
    const double relaxed[3] = {deg(35), deg(45), deg(30)};
    for (int f = 2; f <= 3; ++f) {
      curl(base_, f, relaxed);
      const Vec3 from_tip =
          rotation_ * (fingertip_position(hand_, in_hand_frame(base_), f) - tip_in_hand_);
      z_[thumb_element + f] = z_[plectrum_element] + from_picking_frame(from_tip).z;
    }
  }

  // Fingers: the hand points across the strings towards string 1, tilted 30 degrees down, the
  // palm over the strings, the thumb towards the nut; the wrist placed (coarse grid) where every
  // finger reaches the strings it may pluck, low and high, with its knuckles and palm clear.
  void place_fingers_wrist() {
    base_ = Pose{};
    const double c = std::cos(deg(30)), s = std::sin(deg(30));
    set_rotation(Mat3(Vec3(-c, -s, 0), Vec3(s, -c, 0), Vec3(0, 0, 1)));
    const double little[3] = {deg(60), deg(80), deg(55)}, open[3] = {deg(40), deg(40), deg(27)};
    for (int f = 1; f <= kFingerCount; ++f) curl(base_, f, f == 4 ? little : open);
    base_[pose_index::thumb_pip] = 0.4;
    base_[pose_index::thumb_dip] = 0.32;
    const int strings = board_.string_count(), half = strings / 2;
    // The thumb's rest: above the middle of its strings.
    const auto thumb_rest = [&] {
      return to_picking_frame(
          Vec3(board_.string_x(std::max(1, (half + 1 + strings) / 2), z_[thumb_element]),
               high_[thumb_element], z_[thumb_element]));
    };
    const auto cost = [&](const Vec3& at) {
      Pose p = base_;
      set_wrist(p, at);
      double sum = 0;
      for (int e = thumb_element; e <= ring_element; ++e) {
        int lo = e == thumb_element ? std::max(1, half) : 1;
        int hi = e == thumb_element ? strings : std::max(1, half);
        for (int string = 1; string <= strings; ++string)
          if ((plan_.written_strings[e] >> string) & 1u)
            lo = std::min(lo, string), hi = std::max(hi, string);
        for (int string : {lo, hi})
          for (double y : {low_[e], high_[e]})
            for (double side : {-o_.approach, o_.follow}) {
              const Vec3 target =
                  to_picking_frame(Vec3(board_.string_x(string, z_[e]) + side, y, z_[e]));
              const double err = e == thumb_element
                                     ? solve_thumb_ik(hand_, p, target, 0.8, 8)
                                     : solve_finger_ik(hand_, limits_, p, e - thumb_element, target,
                                                       1e-4, IkSearch::closed_form)
                                           .error;
              sum += (y == low_[e] ? 10.0 : 1.0) * err * err; // reaching down matters most
              // The finger's bones clear of the strings it does not pluck.
              const HandFrames f = picking_hand_frames(hand_, p);
              const int tip =
                  e == thumb_element ? int(thumb_tip) : fingertip_joint(e - thumb_element);
              for (int j = tip - 2; j <= tip; ++j)
                for (int other = 1; other <= strings; ++other)
                  if (other != string) {
                    const double in = string_intrusion(board_, other, f.position[kParent[j]],
                                                       f.position[j], hand_.pad_radius) +
                                      0.001;
                    if (in > 0) sum += 30 * in * in;
                  }
            }
      }
      // The palm and knuckles well above the strings.
      const HandFrames f = picking_hand_frames(hand_, p);
      for (int j : {int(wrist), int(index_mcp), int(middle_mcp), int(ring_mcp), int(little_mcp),
                    int(little_tip), int(little_dip)}) {
        const double clear = f.position[j].y - hand_.pad_radius - board_.string_height - 0.008;
        if (clear < 0) sum += 10 * clear * clear;
      }
      return sum;
    };
    const Vec3 centre = to_picking_frame(Vec3(0.0, 0.0, z_[index_element]));
    Vec3 best = centre + Vec3(0.09, 0.06, 0.0);
    set_wrist(base_, best);
    seed_thumb_ik(hand_, base_, thumb_rest());
    double best_cost = cost(best);
    for (double step : {0.02, 0.008, 0.003}) {
      const Vec3 from = best;
      for (int i = -3; i <= 3; ++i)
        for (int j = -3; j <= 3; ++j)
          for (int k = -2; k <= 2; ++k) {
            const Vec3 w = from + Vec3(i, j, k) * step;
            const double value = cost(w);
            if (value < best_cost) best_cost = value, best = w;
          }
    }
    set_wrist(base_, best);
    seed_thumb_ik(hand_, base_, thumb_rest());
  }

  const Fretboard& board_;
  const HandSkeleton& hand_;
  PickingOptions o_;
  JointLimits limits_;
  ForearmRest forearm_rest_;
  PickingPlan plan_;
  std::size_t frames_ = 0;
  std::array<double, kPickingElementCount> z_{}, low_{}, high_{};
  Pose base_{};
  WristFrame base_wrist_;
  std::array<ReachTable, 3> reach_; // fingers mode: index, middle, ring
  Mat3 rotation_{1.0};
  Vec3 grip_in_hand_{0.0}, tip_in_hand_{0.0};
  double grip_error_ = 0;
  bool hybrid_ = false; // pick mode: middle and ring pluck the strings a chord's gap leaves
};

// Every frame of a picking hand: poses in the picking frame and the metric's view of each.
struct PickingPerformance {
  double fps = 60.0;
  PickingMode mode = PickingMode::pick;
  std::vector<Pose> poses;
  std::vector<RightHandFrame> frames;
};

inline PickingPerformance perform_picking(const Score& score, const Fretboard& board,
                                          const HandSkeleton& hand,
                                          const PickingOptions& options = {}) {
  const PickingHand picker(score, board, hand, options);
  PickingPerformance out;
  out.fps = options.fps;
  out.mode = picker.mode();
  out.poses.resize(picker.frame_count());
  out.frames.resize(picker.frame_count());
  for (std::size_t k = 0; k < picker.frame_count(); ++k)
    picker.frame(k, out.poses[k], &out.frames[k]);
  return out;
}

} // namespace frethand
