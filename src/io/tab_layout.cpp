// The written-music layout the tab writers share; see tab_layout.hpp.
#include "tab_layout.hpp"

#include <frethand/plan/played_order.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace frethand::io::layout {
namespace {

constexpr long kWhole = 4 * kTicksPerQuarter;
constexpr long kMaxTicks = 100'000 * kWhole; // a hundred thousand 4/4 bars
constexpr long kMaxSnap = 240;               // a moved boundary stays within a 16th

// Every value, longest first. Dots and tuplets in alphaTab's integer tick arithmetic (which
// alphaTex readers share); double dots only where it is exact.
std::vector<Value> all_values() {
  std::vector<Value> out;
  for (int type = 1; type <= 128; type *= 2) {
    const long plain = kWhole / type;
    out.push_back(Value{type, 0, 0, 0, plain});
    out.push_back(Value{type, 1, 0, 0, plain + plain / 2});
    if (plain % 4 == 0) out.push_back(Value{type, 2, 0, 0, plain + plain / 4 * 3});
    out.push_back(Value{type, 0, 3, 2, plain * 2 / 3});
    out.push_back(Value{type, 0, 5, 4, plain * 4 / 5});
  }
  std::sort(out.begin(), out.end(),
            [](const Value& a, const Value& b) { return a.ticks > b.ticks; });
  return out;
}

long even_ticks(double quarters) { return 2 * std::lround(quarters * kTicksPerQuarter / 2); }

// Time signature of a bar of `length` ticks (the smallest beat type that counts it whole).
bool time_signature(long length, int& beats, int& beat_type) {
  for (int den = 4; den <= 64; den *= 2) {
    const long unit = kWhole / den;
    if (length % unit == 0 && length / unit <= 128) {
      beats = static_cast<int>(length / unit);
      beat_type = den;
      return true;
    }
  }
  return false;
}

struct Beat {
  long start = 0, end = 0;
  std::vector<const Note*> notes;
};

// A stretch of one voice in one bar: a beat's part, or a rest (beat null).
struct Segment {
  long start = 0, end = 0;
  const Beat* beat = nullptr;
  bool tie_in = false, tie_out = false;
  double tempo = 0;
};

// Moves the inner boundaries of `at` (the first and last stay) to the nearest even ticks whose
// spans the values fill; false when none is within kMaxSnap.
bool snap(std::vector<long>& at, ValueTable& values, std::size_t& moved) {
  const long end = at.back();
  for (std::size_t i = 1; i + 1 < at.size(); ++i) {
    const long want = at[i];
    long found = -1;
    for (long d = 0; d <= kMaxSnap && found < 0; d += 2) {
      for (const long q : {want - d, want + d}) {
        if (q <= at[i - 1] || q >= end) continue;
        if (values.of(q - at[i - 1]).empty() || values.of(end - q).empty()) continue;
        found = q;
        break;
      }
    }
    if (found < 0) return false;
    if (found != want) ++moved;
    at[i] = found;
  }
  return at.size() < 2 || !values.of(end - at[at.size() - 2]).empty();
}

} // namespace

const char* type_name(int type) {
  switch (type) {
  case 1: return "whole";
  case 2: return "half";
  case 4: return "quarter";
  case 8: return "eighth";
  case 16: return "16th";
  case 32: return "32nd";
  case 64: return "64th";
  default: return "128th";
  }
}

const std::vector<Value>& ValueTable::of(long ticks) {
  if (auto it = known_.find(ticks); it != known_.end()) return it->second;
  std::vector<Value>& out = known_[ticks];
  if (ticks <= 0 || ticks > kMaxTicks) return out;
  // Fewest values, then fewest tuplets: cost_[t] for every t up to the longest span asked for.
  static const std::vector<Value> values = all_values();
  constexpr long kNone = std::numeric_limits<long>::max();
  if (cost_.empty()) cost_.push_back(0), last_.push_back(-1);
  for (long t = static_cast<long>(cost_.size()); t <= ticks; ++t) {
    long best = kNone;
    int choice = -1;
    for (std::size_t v = 0; v < values.size(); ++v) {
      const long rest = t - values[v].ticks;
      if (rest < 0 || cost_[static_cast<std::size_t>(rest)] == kNone) continue;
      const long c = cost_[static_cast<std::size_t>(rest)] + 16 + (values[v].tuplet ? 1 : 0);
      if (c < best) best = c, choice = static_cast<int>(v);
    }
    cost_.push_back(best);
    last_.push_back(choice);
  }
  if (cost_[static_cast<std::size_t>(ticks)] == kNone) return out;
  for (long t = ticks; t > 0;) {
    const Value& v = values[static_cast<std::size_t>(last_[static_cast<std::size_t>(t)])];
    out.push_back(v);
    t -= v.ticks;
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const Value& a, const Value& b) { return a.ticks > b.ticks; });
  return out;
}

Layout lay_out(const Score& score) {
  Layout out;
  ValueTable values;
  const auto tick_of = [&](double seconds) {
    const double q = detail::written_quarter(score.tempo_map, seconds);
    if (!std::isfinite(q) || q < 0 || q * kTicksPerQuarter > kMaxTicks)
      throw std::invalid_argument("a note lies beyond what a tab can write");
    const long t = even_ticks(q);
    if (std::abs(q * kTicksPerQuarter - static_cast<double>(t)) > 1.0) ++out.moved;
    return t;
  };

  // The notes as beats per track, and where they end.
  std::vector<int> tracks;
  for (const Note& n : score.notes)
    if (std::find(tracks.begin(), tracks.end(), n.track) == tracks.end()) tracks.push_back(n.track);
  std::sort(tracks.begin(), tracks.end());
  std::vector<std::vector<Beat>> beats(tracks.size());
  long end = 0;
  for (std::size_t ti = 0; ti < tracks.size(); ++ti) {
    const std::vector<int>& tuning = tuning_of_track(score, tracks[ti]);
    std::vector<std::pair<std::pair<long, long>, const Note*>> timed;
    for (const Note& n : score.notes) {
      if (n.track != tracks[ti]) continue;
      if (!n.has_tab())
        throw std::invalid_argument("a note has a pitch but no string and fret (place it first)");
      if (n.string > static_cast<int>(tuning.size()) || n.fret < 0 || n.fret > 99)
        throw std::invalid_argument("string " + std::to_string(n.string) + " fret " +
                                    std::to_string(n.fret) + " is not on track " +
                                    std::to_string(n.track) + "'s neck");
      const long start = tick_of(n.onset);
      long stop = tick_of(n.onset + n.duration);
      if (stop <= start) { // too short to write: the shortest value
        stop = start + 20;
        ++out.moved;
      }
      timed.push_back({{start, stop}, &n});
      end = std::max(end, stop);
    }
    std::stable_sort(timed.begin(), timed.end(), [](const auto& a, const auto& b) {
      return a.first < b.first || (a.first == b.first && a.second->string < b.second->string);
    });
    for (const auto& timed_note : timed) {
      // Named copies: C++17 lambdas cannot capture structured bindings.
      const auto& span = timed_note.first;
      const Note* note = timed_note.second;
      // A beat holds one note per string; a second note on a string starts another beat. The
      // notes come by (start, end), so the beats of this span are the last ones.
      Beat* fits = nullptr;
      for (auto b = beats[ti].rbegin(); b != beats[ti].rend() && !fits; ++b) {
        if (b->start != span.first || b->end != span.second) break;
        if (std::none_of(b->notes.begin(), b->notes.end(),
                         [&](const Note* m) { return m->string == note->string; }))
          fits = &*b;
      }
      if (fits)
        fits->notes.push_back(note);
      else
        beats[ti].push_back(Beat{span.first, span.second, {note}});
    }
  }

  // The bars: as played, as written, else 4/4; filled up to the last note.
  struct Span {
    long start, length;
  };
  std::vector<Span> bars;
  const auto add_bar = [&](long start, long length) {
    long at = bars.empty() ? 0 : bars.back().start + bars.back().length;
    if (length <= 0 || start + length <= at) return;
    for (; start > at; at = bars.back().start + bars.back().length) // a gap the bar table leaves
      bars.push_back(Span{at, std::min(kWhole, start - at)});
    bars.push_back(Span{at, start + length - at});
  };
  if (!score.played_bars.empty()) {
    for (const PlayedBar& p : score.played_bars)
      if (p.bar >= 0 && static_cast<std::size_t>(p.bar) < score.bars.size())
        add_bar(even_ticks(p.quarter_position),
                even_ticks(score.bars[static_cast<std::size_t>(p.bar)].quarters));
  } else {
    for (const Bar& b : score.bars) add_bar(even_ticks(b.quarter_position), even_ticks(b.quarters));
  }
  while (bars.empty() || bars.back().start + bars.back().length < end)
    add_bar(bars.empty() ? 0 : bars.back().start + bars.back().length, kWhole);

  // Tempo changes after the first, by tick.
  std::map<long, double> tempos;
  out.bpm = score.initial_bpm();
  for (std::size_t i = 1; i < score.tempo_map.size(); ++i) {
    const long t = even_ticks(score.tempo_map[i].quarter_position);
    if (t <= 0)
      out.bpm = score.tempo_map[i].bpm;
    else
      tempos[t] = score.tempo_map[i].bpm;
  }

  for (std::size_t ti = 0; ti < tracks.size(); ++ti) {
    LaidTrack track;
    track.track = tracks[ti];
    if (static_cast<std::size_t>(tracks[ti]) < score.track_names.size())
      track.name = score.track_names[static_cast<std::size_t>(tracks[ti])];
    track.tuning = tuning_of_track(score, tracks[ti]);
    track.capo = capo_of_track(score, tracks[ti]);
    // Voices: each beat in the first voice free at its start.
    std::vector<Beat>& bs = beats[ti];
    std::stable_sort(bs.begin(), bs.end(), [](const Beat& a, const Beat& b) {
      return a.start < b.start || (a.start == b.start && a.end > b.end);
    });
    std::vector<std::vector<const Beat*>> voices;
    std::vector<long> free_at;
    for (const Beat& b : bs) {
      std::size_t v = 0;
      while (v < voices.size() && free_at[v] > b.start) ++v;
      if (v == voices.size()) voices.emplace_back(), free_at.push_back(0);
      voices[v].push_back(&b);
      free_at[v] = b.end;
    }
    if (voices.empty()) voices.emplace_back();
    std::vector<std::size_t> next(voices.size(), 0); // first beat of each voice not yet past

    for (std::size_t bi = 0; bi < bars.size(); ++bi) {
      const long bar_start = bars[bi].start, bar_end = bar_start + bars[bi].length;
      LaidBar bar;
      bar.start = bar_start;
      bar.length = bars[bi].length;
      if (!time_signature(bar.length, bar.beats, bar.beat_type))
        throw std::invalid_argument("bar " + std::to_string(bi + 1) + " lasts " +
                                    std::to_string(bar.length) +
                                    " ticks, which no time signature counts");
      bar.voices.resize(voices.size());
      for (std::size_t v = 0; v < voices.size(); ++v) {
        std::vector<Segment> segments;
        long cursor = bar_start;
        while (next[v] < voices[v].size() && voices[v][next[v]]->end <= bar_start) ++next[v];
        for (std::size_t k = next[v]; k < voices[v].size() && voices[v][k]->start < bar_end; ++k) {
          const Beat* b = voices[v][k];
          const long s = std::max(b->start, bar_start), e = std::min(b->end, bar_end);
          if (s > cursor) segments.push_back(Segment{cursor, s});
          segments.push_back(Segment{s, e, b, b->start<bar_start, b->end> bar_end});
          cursor = e;
        }
        if (segments.empty() && v > 0) continue; // a voice silent in this bar
        if (cursor < bar_end) segments.push_back(Segment{cursor, bar_end});
        if (v == 0) { // the tempo changes start segments of the first voice
          for (auto it = tempos.lower_bound(bar_start); it != tempos.end() && it->first < bar_end;
               ++it) {
            for (std::size_t k = 0; k < segments.size(); ++k) {
              Segment& seg = segments[k];
              if (it->first == seg.start) seg.tempo = it->second;
              if (it->first <= seg.start || it->first >= seg.end) continue;
              Segment later = seg;
              later.start = it->first;
              later.tempo = it->second;
              later.tie_in = seg.beat != nullptr;
              seg.end = it->first;
              seg.tie_out = seg.beat != nullptr;
              segments.insert(segments.begin() + static_cast<std::ptrdiff_t>(k) + 1, later);
              break;
            }
          }
        }
        std::vector<long> at = {segments.front().start};
        for (const Segment& seg : segments) at.push_back(seg.end);
        if (!snap(at, values, out.moved))
          throw std::invalid_argument("bar " + std::to_string(bi + 1) +
                                      ": the notes cannot be written as note values");
        long offset = 0;
        for (std::size_t k = 0; k < segments.size(); ++k) {
          const Segment& seg = segments[k];
          const std::vector<Value>& parts = values.of(at[k + 1] - at[k]);
          for (std::size_t p = 0; p < parts.size(); ++p) {
            LaidBeat beat;
            beat.start = offset;
            beat.value = parts[p];
            if (p == 0) beat.tempo = seg.tempo;
            if (seg.beat)
              for (const Note* n : seg.beat->notes)
                beat.notes.push_back(
                    LaidNote{n, p > 0 || seg.tie_in, p + 1 < parts.size() || seg.tie_out});
            offset += parts[p].ticks;
            bar.voices[v].push_back(std::move(beat));
          }
        }
      }
      track.bars.push_back(std::move(bar));
    }
    out.tracks.push_back(std::move(track));
  }
  return out;
}

} // namespace frethand::io::layout
