// GpSong -> Score with alphaTab 1.8.4's timing (see gp_model.hpp for the rules and why).
#include "gp_model.hpp"

#include "errors.hpp"
#include "timing.hpp"

#include <algorithm>
#include <optional>

namespace frethand::io::gp {

std::int64_t note_value_ticks(int denominator, int dots, int tuplet_num, int tuplet_den) {
  std::int64_t ticks = 0; // a zero denominator lasts nothing (alphaTab: 3840 / 0 -> 0)
  if (denominator > 0) ticks = 4 * kTicksPerQuarter / denominator;
  if (denominator < 0) ticks = 4 * kTicksPerQuarter * -static_cast<std::int64_t>(denominator);
  if (dots == 2) ticks += ticks / 4 * 3;
  if (dots == 1) ticks += ticks / 2;
  if (tuplet_den > 0 && tuplet_num >= 0)
    ticks = tuplet_num == 0 ? 0 : ticks * tuplet_den / tuplet_num;
  return ticks;
}

void apply_slide_flags(GpNote& note, long flags) {
  if (flags & 0x01)
    note.slide_out = SlideOut::shift;
  else if (flags & 0x02)
    note.slide_out = SlideOut::legato;
  else if (flags & 0x04)
    note.techniques |= Technique::slide_out_down;
  else if (flags & 0x08)
    note.techniques |= Technique::slide_out_up;
  if (flags & 0x10)
    note.techniques |= Technique::slide_in_below;
  else if (flags & 0x20)
    note.techniques |= Technique::slide_in_above;
}

namespace {

// Tie, legato and slide partners are looked for at most this many bars away (alphaTab's
// Note._maxOffsetForSameLineSearch), and (our bound, so that a hostile bar of a million beats
// cannot make this quadratic) at most this many beats away.
constexpr int kPartnerSearchBars = 3;
constexpr int kPartnerSearchBeats = 4096;

struct BeatRef {
  int bar = -1, voice = -1, beat = -1;
  bool valid() const { return bar >= 0; }
};
struct NoteRef {
  BeatRef beat;
  int note = -1;
};

// Where each beat of one staff sounds, and how its notes are linked; indexed [bar][voice][beat].
struct StaffTiming {
  std::vector<std::vector<std::vector<std::int64_t>>> start, length;
  std::vector<std::vector<std::vector<std::vector<NoteRef>>>> tie_next; // per note
};

bool is_rest(const GpBeat& b) { return b.empty || b.notes.empty(); }

class StaffPass {
public:
  StaffPass(GpStaff& staff, const std::vector<std::int64_t>& bar_lengths) : s_(staff) {
    // Every staff has every bar and every voice at least one beat, as alphaTab's consolidate()
    // (which pads with bar 1's voice count; Guitar Pro writes at most 4 voices, and a padded
    // voice holds one empty beat, so more would change nothing).
    const std::size_t voices =
        s_.bars.empty() ? 1 : std::clamp<std::size_t>(s_.bars[0].voices.size(), 1, 4);
    while (s_.bars.size() < bar_lengths.size()) s_.bars.emplace_back().voices.resize(voices);
    for (GpBar& bar : s_.bars)
      for (GpVoice& v : bar.voices)
        if (v.beats.empty()) v.beats.emplace_back().empty = true;
    t_.start.resize(s_.bars.size());
    t_.length.resize(s_.bars.size());
    t_.tie_next.resize(s_.bars.size());
    for (std::size_t b = 0; b < s_.bars.size(); ++b) {
      const auto& voices_b = s_.bars[b].voices;
      t_.start[b].resize(voices_b.size());
      t_.length[b].resize(voices_b.size());
      t_.tie_next[b].resize(voices_b.size());
      for (std::size_t v = 0; v < voices_b.size(); ++v) {
        t_.start[b][v].assign(voices_b[v].beats.size(), 0);
        t_.length[b][v].assign(voices_b[v].beats.size(), 0);
        t_.tie_next[b][v].resize(voices_b[v].beats.size());
        for (std::size_t i = 0; i < voices_b[v].beats.size(); ++i)
          t_.tie_next[b][v][i].assign(voices_b[v].beats[i].notes.size(), NoteRef{});
      }
    }
    for (std::size_t b = 0; b < s_.bars.size() && b < bar_lengths.size(); ++b) {
      for (std::size_t v = 0; v < s_.bars[b].voices.size(); ++v) {
        link_ties(static_cast<int>(b), static_cast<int>(v));
        place_voice(static_cast<int>(b), static_cast<int>(v), bar_lengths[b]);
      }
    }
    for (std::size_t b = 0; b < s_.bars.size(); ++b)
      for (std::size_t v = 0; v < s_.bars[b].voices.size(); ++v)
        link_legato(static_cast<int>(b), static_cast<int>(v));
  }

  const StaffTiming& timing() const { return t_; }
  GpBeat& beat(BeatRef r) { return s_.bars[r.bar].voices[r.voice].beats[r.beat]; }

  // A voice lasts from its first beat's start to its last beat's end (0 when all beats are empty).
  std::int64_t voice_length(int b, int v) const {
    const auto& beats = s_.bars[b].voices[v].beats;
    if (std::all_of(beats.begin(), beats.end(), [](const GpBeat& x) { return x.empty; })) return 0;
    const std::size_t last = beats.size() - 1;
    return t_.start[b][v][last] + t_.length[b][v][last] - t_.start[b][v][0];
  }

private:
  // The beat before / after `r` along its voice, crossing into the neighbouring bar's voice of
  // the same index (alphaTab's Voice._chain).
  BeatRef previous(BeatRef r) const {
    if (r.beat > 0) return {r.bar, r.voice, r.beat - 1};
    if (r.bar == 0) return {};
    const auto& voices = s_.bars[r.bar - 1].voices;
    if (static_cast<std::size_t>(r.voice) >= voices.size()) return {};
    return {r.bar - 1, r.voice, static_cast<int>(voices[r.voice].beats.size()) - 1};
  }
  BeatRef next(BeatRef r) const {
    if (static_cast<std::size_t>(r.beat + 1) < s_.bars[r.bar].voices[r.voice].beats.size())
      return {r.bar, r.voice, r.beat + 1};
    if (static_cast<std::size_t>(r.bar + 1) >= s_.bars.size()) return {};
    if (static_cast<std::size_t>(r.voice) >= s_.bars[r.bar + 1].voices.size()) return {};
    return {r.bar + 1, r.voice, 0};
  }
  // The note a beat holds on `string` (the last one written there, as alphaTab's lookup).
  int note_on_string(BeatRef r, int string) {
    const auto& notes = beat(r).notes;
    for (int i = static_cast<int>(notes.size()) - 1; i >= 0; --i)
      if (notes[i].string == string) return i;
    return -1;
  }

  void link_ties(int b, int v) {
    auto& beats = s_.bars[b].voices[v].beats;
    for (int i = 0; i < static_cast<int>(beats.size()); ++i) {
      for (int self = 0; self < static_cast<int>(beats[i].notes.size()); ++self) {
        GpNote& n = beats[i].notes[self];
        if (!n.tie_destination) continue;
        n.tie_destination = false; // unless an origin turns up
        int steps = 0;
        for (BeatRef p = previous({b, v, i});
             p.valid() && p.bar >= b - kPartnerSearchBars && ++steps <= kPartnerSearchBeats;
             p = previous(p)) {
          const int k = note_on_string(p, n.string);
          if (k < 0) continue;
          n.tie_destination = true;
          n.fret = beat(p).notes[k].fret;
          t_.tie_next[p.bar][p.voice][p.beat][k] = NoteRef{{b, v, i}, self};
          break;
        }
      }
    }
  }

  // Hammer-ons, pull-offs and slides into the next note on the same string; without one the
  // mark is dropped (alphaTab's Note.finish).
  void link_legato(int b, int v) {
    auto& beats = s_.bars[b].voices[v].beats;
    for (int i = 0; i < static_cast<int>(beats.size()); ++i) {
      for (GpNote& n : beats[i].notes) {
        const bool slide = n.slide_out == SlideOut::shift || n.slide_out == SlideOut::legato;
        if (!n.hopo_origin && !slide) continue;
        const GpNote* target = nullptr;
        int steps = 0;
        for (BeatRef q = next({b, v, i});
             q.valid() && q.bar <= b + kPartnerSearchBars && ++steps <= kPartnerSearchBeats;
             q = next(q)) {
          const int k = note_on_string(q, n.string);
          if (k >= 0) {
            target = &beat(q).notes[k];
            break;
          }
        }
        if (!target) continue;
        if (n.hopo_origin)
          n.techniques |= target->fret < n.fret ? Technique::pull_off : Technique::hammer_on;
        if (n.slide_out == SlideOut::shift) n.techniques |= Technique::slide_shift;
        if (n.slide_out == SlideOut::legato) n.techniques |= Technique::slide_legato;
      }
    }
  }

  // Start and length of every beat of one voice (alphaTab's Voice.finish): grace beats last
  // 1/32, 1/64 or 1/128 of a whole by the size of their group; a before-beat group takes its
  // time from the beat before it (possibly in the previous bar, or from before the song), an
  // on-beat group from its main beat.
  void place_voice(int b, int v, std::int64_t bar_length) {
    const auto& beats = s_.bars[b].voices[v].beats;
    auto& start = t_.start[b][v];
    auto& length = t_.length[b][v];
    const int n = static_cast<int>(beats.size());
    std::vector<int> group_first(n, -1); // for a main beat: first beat of its grace group
    std::vector<int> group_size(n, 0);   // for a grace beat: size of its group
    for (int i = 0; i < n;) {
      if (beats[i].grace == Grace::none) {
        ++i;
        continue;
      }
      int j = i;
      while (j < n && beats[j].grace != Grace::none) ++j;
      for (int k = i; k < j; ++k) group_size[k] = j - i;
      if (j < n) group_first[j] = i;
      i = j;
    }
    std::int64_t tick = 0;
    for (int i = 0; i < n; ++i) {
      const GpBeat& x = beats[i];
      if (x.grace != Grace::none) {
        length[i] = group_size[i] == 1 ? 120 : group_size[i] == 2 ? 60 : 30;
      } else if (is_rest(x) && n == 1 && x.whole) {
        length[i] = bar_length;
      } else {
        length[i] = x.ticks;
      }
      if (x.grace == Grace::none && group_first[i] >= 0) {
        const int g = group_first[i];
        const std::int64_t stolen = start[i - 1] + length[i - 1] - start[g];
        if (beats[g].grace == Grace::before_beat) {
          const BeatRef p = previous({b, v, g});
          if (p.valid()) t_.length[p.bar][p.voice][p.beat] -= stolen;
          tick = p.valid() && p.bar == b ? start[p.beat] + length[p.beat] : -stolen;
          for (int k = g; k < i; ++k) {
            start[k] = tick;
            tick += length[k];
          }
        } else {
          length[i] -= stolen;
          tick = start[i - 1] + length[i - 1];
        }
      }
      start[i] = tick;
      tick += length[i];
    }
  }

  GpStaff& s_;
  StaffTiming t_;
};

// Seconds at a tick for a stepwise tempo map.
// Stepwise tempo over ticks with O(log n) lookups (timing.hpp's map is linear per query, too slow
// for a hostile file with many thousands of mix-table changes).
class TickTempo {
public:
  struct Event {
    double tick;
    double bpm;
  };
  explicit TickTempo(std::vector<Event> events) {
    std::stable_sort(events.begin(), events.end(),
                     [](const Event& a, const Event& b) { return a.tick < b.tick; });
    // Before the first event the player runs at its default of 120 bpm.
    if (events.empty() || events.front().tick > 0) events.insert(events.begin(), {0, 120});
    for (const Event& e : events) {
      if (!points_.empty() && points_.back().tick == e.tick) {
        points_.back().bpm = e.bpm; // the last event at one tick wins
        continue;
      }
      const double seconds = points_.empty() ? 0 : seconds_at(e.tick);
      points_.push_back({e.tick, e.bpm, seconds});
    }
  }
  double seconds_at(double tick) const {
    auto it = std::upper_bound(points_.begin(), points_.end(), tick,
                               [](double t, const Point& p) { return t < p.tick; });
    const Point& p = it == points_.begin() ? points_.front() : *(it - 1);
    return p.seconds + (tick - p.tick) * 60.0 / (p.bpm * kTicksPerQuarter);
  }
  std::vector<TempoChange> changes() const {
    std::vector<TempoChange> out;
    for (const Point& p : points_) {
      if (!out.empty() && out.back().bpm == p.bpm) continue;
      out.push_back({p.seconds, p.tick / kTicksPerQuarter, p.bpm});
    }
    return out;
  }

private:
  struct Point {
    double tick, bpm, seconds;
  };
  std::vector<Point> points_;
};

} // namespace

Score build_score(GpSong song) {
  const std::size_t bars = song.master_bars.size();
  // Bar lengths by time signature; a pickup bar is measured after its voices are placed.
  std::vector<std::int64_t> bar_length(bars);
  for (std::size_t i = 0; i < bars; ++i) {
    const GpMasterBar& m = song.master_bars[i];
    bar_length[i] = m.numerator * note_value_ticks(m.denominator, 0, -1, -1);
  }

  std::vector<std::vector<StaffPass>> passes(song.tracks.size());
  for (std::size_t t = 0; t < song.tracks.size(); ++t) {
    passes[t].reserve(song.tracks[t].staves.size());
    for (GpStaff& staff : song.tracks[t].staves) passes[t].emplace_back(staff, bar_length);
  }
  for (std::size_t i = 0; i < bars; ++i) {
    if (!song.master_bars[i].anacrusis) continue;
    std::int64_t longest = 0;
    for (std::size_t t = 0; t < passes.size(); ++t)
      for (std::size_t s = 0; s < passes[t].size(); ++s)
        for (std::size_t v = 0; v < song.tracks[t].staves[s].bars[i].voices.size(); ++v)
          longest = std::max(longest,
                             passes[t][s].voice_length(static_cast<int>(i), static_cast<int>(v)));
    bar_length[i] = longest;
  }
  std::vector<std::int64_t> bar_start(bars + 1, 0);
  for (std::size_t i = 0; i < bars; ++i) bar_start[i + 1] = bar_start[i] + bar_length[i];

  // Grace notes before the very first beat start before tick 0: the player shifts every event
  // after bar 1's tempo by that much (alphaTab's MidiFileGenerator._detectTickShift).
  std::int64_t shift = 0;
  for (std::size_t t = 0; t < passes.size(); ++t)
    for (std::size_t s = 0; s < passes[t].size(); ++s) {
      const GpStaff& staff = song.tracks[t].staves[s];
      if (staff.bars.empty()) continue;
      for (std::size_t v = 0; v < staff.bars[0].voices.size(); ++v) {
        const auto& beats = staff.bars[0].voices[v].beats;
        if (std::all_of(beats.begin(), beats.end(), [](const GpBeat& x) { return x.empty; }))
          continue;
        shift = std::max(shift, -passes[t][s].timing().start[0][v][0]);
      }
    }

  // Tempo events: by ratio of the bar, or at the onset of the beat that carried them.
  std::vector<std::vector<std::optional<double>>> slot_tick(bars);
  for (std::size_t i = 0; i < bars; ++i) slot_tick[i].resize(song.master_bars[i].tempos.size());
  for (std::size_t t = 0; t < passes.size(); ++t)
    for (std::size_t s = 0; s < passes[t].size(); ++s) {
      const GpStaff& staff = song.tracks[t].staves[s];
      for (std::size_t b = 0; b < bars; ++b)
        for (std::size_t v = 0; v < staff.bars[b].voices.size(); ++v)
          for (std::size_t i = 0; i < staff.bars[b].voices[v].beats.size(); ++i) {
            const int slot = staff.bars[b].voices[v].beats[i].tempo_slot;
            if (slot >= 0 && static_cast<std::size_t>(slot) < slot_tick[b].size())
              slot_tick[b][slot] = static_cast<double>(passes[t][s].timing().start[b][v][i]);
          }
    }
  std::vector<TickTempo::Event> events;
  Score score;
  score.bars.resize(bars);
  for (std::size_t i = 0; i < bars; ++i) {
    const GpMasterBar& m = song.master_bars[i];
    Bar& bar = score.bars[i];
    // Notes sound `shift` ticks late (bar 1's tempo does not), so bars start there on the axis.
    const std::int64_t start = bar_start[i] + shift;
    bar.quarter_position = static_cast<double>(start) / kTicksPerQuarter;
    bar.quarters = static_cast<double>(bar_length[i]) / kTicksPerQuarter;
    bar.repeat_start = m.repeat_start;
    bar.repeat_count = m.repeat_count;
    bar.endings = m.endings;
    bar.marks = m.marks;
    const auto& tempos = m.tempos;
    for (std::size_t k = 0; k < tempos.size(); ++k) {
      const double bpm = tempos[k].bpm;
      if (!(bpm >= kMinBpm && bpm <= kMaxBpm)) continue; // also drops NaN
      const double in_bar =
          slot_tick[i][k] ? *slot_tick[i][k] : tempos[k].ratio * static_cast<double>(bar_length[i]);
      const double tick = static_cast<double>(bar_start[i] + (i > 0 ? shift : 0)) + in_bar;
      events.push_back({tick, bpm});
      // Bar 1's tempos sound before the shift the first time only: a replayed bar 1 has them
      // shifted like its notes, as alphaTab's player adds them after it knows the shift.
      bar.tempos.push_back({in_bar / kTicksPerQuarter, bpm});
    }
    std::stable_sort(bar.tempos.begin(), bar.tempos.end(),
                     [](const BarTempo& a, const BarTempo& b) { return a.offset < b.offset; });
  }
  const TickTempo tempo(std::move(events));

  score.tempo_map = tempo.changes();
  bool have_tuning = false;
  for (std::size_t t = 0; t < song.tracks.size(); ++t) {
    GpTrack& track = song.tracks[t];
    score.track_names.push_back(track.name);
    score.track_tunings.emplace_back();
    score.track_capos.emplace_back(0);
    for (std::size_t s = 0; s < track.staves.size(); ++s) {
      const GpStaff& staff = track.staves[s];
      if (staff.percussion || staff.tuning.empty()) continue;
      if (score.track_tunings.back().empty()) {
        score.track_tunings.back() = staff.tuning;
        score.track_capos.back() = staff.capo;
      }
      if (!have_tuning) score.tuning = staff.tuning;
      have_tuning = true;
      const StaffTiming& tm = passes[t][s].timing();
      const int strings = static_cast<int>(staff.tuning.size());
      // A simile bar sounds the notes of the bar it repeats, in its own time.
      const std::vector<std::size_t> sources =
          simile_sources(bars, [&](std::size_t i) { return staff.bars[i].simile; });
      for (std::size_t b = 0; b < bars; ++b) {
        const std::size_t src = sources[b];
        const std::int64_t moved = bar_start[b] - bar_start[src];
        for (std::size_t v = 0; v < staff.bars[src].voices.size(); ++v) {
          const auto& beats = staff.bars[src].voices[v].beats;
          for (std::size_t i = 0; i < beats.size(); ++i) {
            const GpBeat& x = beats[i];
            if (is_rest(x)) continue;
            for (std::size_t k = 0; k < x.notes.size(); ++k) {
              const GpNote& n = x.notes[k];
              if (n.tie_destination || n.string < 1 || n.string > strings) continue;
              const std::int64_t onset = bar_start[src] + tm.start[src][v][i] + shift + moved;
              NoteRef last{{static_cast<int>(src), static_cast<int>(v), static_cast<int>(i)},
                           static_cast<int>(k)};
              Technique tech = n.techniques | x.techniques;
              for (NoteRef r = tm.tie_next[src][v][i][k]; r.note >= 0;
                   r = tm.tie_next[r.beat.bar][r.beat.voice][r.beat.beat][r.note]) {
                last = r;
                tech |= Technique::tie_origin;
              }
              const BeatRef& e = last.beat;
              const std::int64_t end = bar_start[e.bar] + tm.start[e.bar][e.voice][e.beat] +
                                       tm.length[e.bar][e.voice][e.beat] + shift + moved;
              if (x.grace != Grace::none) tech |= Technique::grace;
              if (!n.bend.empty()) tech |= Technique::bend;
              if (n.dead) tech |= Technique::dead_note;
              Note out;
              out.string = n.string;
              out.fret = n.fret;
              out.onset = tempo.seconds_at(static_cast<double>(onset));
              out.duration = tempo.seconds_at(static_cast<double>(end)) - out.onset;
              if (n.finger >= 0 && n.finger <= 4) out.finger = n.finger;
              if (n.right_finger >= 0 && n.right_finger <= 4) out.right_finger = n.right_finger;
              out.pick_stroke = x.pick_stroke;
              out.track = static_cast<int>(t);
              out.voice = static_cast<int>(v);
              out.techniques = tech;
              out.bend = n.bend;
              out.bar = static_cast<int>(b);
              score.notes.push_back(std::move(out));
              if (score.notes.size() > kMaxScoreNotes)
                fail_at_offset(song.path, 0,
                               "more than " + std::to_string(kMaxScoreNotes) +
                                   " notes (simile bars repeat too much)");
            }
          }
        }
      }
    }
  }

  // Duplicates (one fret written twice at one time) are merged by read_score (reader.cpp).
  score.sort_notes();
  return score;
}

} // namespace frethand::io::gp
