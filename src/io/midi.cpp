// Standard MIDI File reader (formats 0 and 1) for read_score_from_bytes (formats.hpp): the notes
// of one track as pitch-only notes (Note::string 0, fret 0, Note::pitch the key), their times from
// the file's tempo map. A string assignment places them on the neck later.
//
// What the reader decides where the format leaves it open (docs/reader_differences.md):
// - Tracks: in format 1 every MTrk chunk is one Score track, the conductor track too, so that
//   --track N counts chunks as sequencers list them; format 0 keeps every channel in its one chunk
//   and is split into one track per channel that plays notes.
// - Default track (ReadOptions::track -1): the first track whose program (the first program
//   change on its channel, in its chunk or else anywhere) is a guitar, General MIDI programs
//   24-31, or whose name (FF 03) contains "guitar"; without one, the first track with notes. The
//   other tracks' notes are not read; a warning says which track was read and what was left.
// - Channel 10 is General MIDI's drum kit: its notes are never read (a warning counts them).
// - Pairing: a note-off (or a note-on of velocity 0) ends the earliest sounding note of its key
//   on its channel in its chunk (first in, first out); a note-on for a key that sounds already
//   starts a second note beside it, as a unison on two strings would. First in, first out also
//   reads a repeated note written "on, then off" at one tick as two whole notes. A note still
//   sounding when its track ends ends there (warning).
// - Running status also continues over meta and sysex events (the spec cancels it there; keeping
//   it reads every valid file the same way and some broken ones as well).
// - Tempo events (FF 51) of every track make one tempo map; time signatures and the other meta
//   events are skipped: without repeats a MIDI file needs no bars (Note::bar -1).
// - Division in SMPTE frames (24, 25, 29.97 or 30 per second): ticks are absolute time, tempo
//   events do not change it.
// Malformed input is one "FILE: offset N: message" line.
#include "byte_cursor.hpp"
#include "errors.hpp"
#include "formats.hpp"
#include "timing.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cstdint>
#include <cstdio>
#include <optional>

namespace frethand::io {
namespace {

constexpr int kChannels = 16;
constexpr int kKeys = 128;
constexpr int kDrumChannel = 9; // "channel 10" as musicians count
constexpr int kFirstGuitarProgram = 24, kLastGuitarProgram = 31;
constexpr int kFirstBassProgram = 32, kLastBassProgram = 39;
constexpr std::array<int, 4> kBassTuning = {43, 38, 33, 28};     // G2 D2 A1 E1
constexpr std::uint32_t kDefaultMicrosecondsPerQuarter = 500000; // 120 BPM

struct MidiNote {
  std::int64_t on = 0, off = -1; // ticks; off -1 while it sounds
  int channel = 0, key = 0;
  std::size_t offset = 0; // of its note-on, for errors
  bool ended_by_track_end = false;
};

struct TrackChunk {
  std::string name;
  std::vector<MidiNote> notes;
  std::array<int, kChannels> first_program; // -1: no program change on that channel
};

struct TempoEvent {
  std::int64_t tick;
  std::uint32_t microseconds_per_quarter;
};

std::string hex_byte(unsigned b) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "0x%02X", b & 0xffu);
  return buf;
}

std::string seconds_text(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", s);
  return buf;
}

// A variable-length quantity: 7 bits a byte, high bit set on all but the last, at most 4 bytes.
std::uint32_t variable_length(ByteCursor& in, const char* what) {
  const std::size_t at = in.position();
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) {
    const std::uint8_t b = in.u8(what);
    v = (v << 7) | (b & 0x7fu);
    if (!(b & 0x80u)) return v;
  }
  fail_at_offset(in.path(), at, std::string(what) + " runs past the 4 bytes of a MIDI number");
}

int data_byte(ByteCursor& in, const char* what) {
  const std::uint8_t b = in.u8(what);
  if (b & 0x80u)
    fail_at_offset(in.path(), in.position() - 1,
                   std::string(what) + " " + hex_byte(b) + " is not a data byte (0x00-0x7F)");
  return b;
}

// The length of a meta or sysex event, which must end inside its chunk.
std::uint32_t event_length(ByteCursor& in, const char* what) {
  const std::size_t at = in.position();
  const std::uint32_t n = variable_length(in, "an event length");
  if (n > in.remaining())
    fail_at_offset(in.path(), at,
                   std::string(what) + " of " + std::to_string(n) +
                       " bytes runs past the end of its track chunk (" +
                       std::to_string(in.remaining()) + " bytes left)");
  return n;
}

// Notes sounding in the chunk being read, oldest first per channel and key. One per file, so
// that a file of many small chunks does not allocate the 2048 queues for each.
class SoundingNotes {
public:
  SoundingNotes() : queues_(kChannels * kKeys) {}

  void start(int channel, int key, std::size_t note) {
    Queue& q = queues_[static_cast<std::size_t>(channel * kKeys + key)];
    if (q.head == q.notes.size()) touched_.push_back(channel * kKeys + key);
    q.notes.push_back(note);
  }
  // The earliest sounding note of the key (first in, first out), or none.
  std::optional<std::size_t> end(int channel, int key) {
    Queue& q = queues_[static_cast<std::size_t>(channel * kKeys + key)];
    if (q.head == q.notes.size()) return std::nullopt;
    const std::size_t note = q.notes[q.head++];
    if (q.head == q.notes.size()) q.notes.clear(), q.head = 0;
    return note;
  }
  // Calls f on every note still sounding and forgets them: the chunk has ended.
  template <class F> void end_all(F f) {
    for (const int k : touched_) {
      Queue& q = queues_[static_cast<std::size_t>(k)];
      while (q.head < q.notes.size()) f(q.notes[q.head++]);
      q.notes.clear(), q.head = 0;
    }
    touched_.clear();
  }

private:
  struct Queue {
    std::vector<std::size_t> notes;
    std::size_t head = 0;
  };
  std::vector<Queue> queues_;
  std::vector<int> touched_; // keys that began sounding since the last end_all
};

// One MTrk chunk, bounded by `in`: its notes, name and first program per channel; its tempo
// events join `tempos`.
TrackChunk read_track_chunk(ByteCursor& in, std::vector<TempoEvent>& tempos,
                            SoundingNotes& sounding) {
  TrackChunk t;
  t.first_program.fill(-1);
  std::int64_t tick = 0;
  int status = 0; // the running status; 0: none yet
  while (in.remaining() > 0) {
    tick += variable_length(in, "a delta time");
    const std::size_t at = in.position();
    const std::uint8_t b = in.u8("an event");
    if (b == 0xFF) {
      const std::uint8_t type = in.u8("a meta event type");
      const std::uint32_t length = event_length(in, "a meta event");
      if (type == 0x2F) break; // End of Track: the rest of the chunk is not events
      if (type == 0x51) {
        if (length != 3)
          fail_at_offset(in.path(), at,
                         "a tempo event has 3 bytes, this one " + std::to_string(length));
        const std::uint32_t us = (static_cast<std::uint32_t>(in.u8("a tempo")) << 16) |
                                 (static_cast<std::uint32_t>(in.u8("a tempo")) << 8) |
                                 in.u8("a tempo");
        // Slower than kMinBpm cannot be written in 24 bits; faster than kMaxBpm is refused.
        if (us < 60e6 / kMaxBpm)
          fail_at_offset(in.path(), at,
                         "tempo of " + std::to_string(us) + " us per quarter is faster than " +
                             std::to_string(static_cast<int>(kMaxBpm)) + " BPM");
        tempos.push_back(TempoEvent{tick, us});
      } else if (type == 0x03 && t.name.empty()) {
        t.name = in.text(length, "a track name");
      } else {
        in.skip(length, "a meta event");
      }
      continue;
    }
    if (b == 0xF0 || b == 0xF7) { // sysex, or its continuation / an escape
      in.skip(event_length(in, "a sysex event"), "a sysex event");
      continue;
    }
    if (b > 0xF0)
      fail_at_offset(in.path(), at, "status byte " + hex_byte(b) + " cannot stand in a MIDI file");
    int first = 0;
    if (b & 0x80u) {
      status = b;
      first = data_byte(in, "a channel message's first data byte");
    } else if (status == 0) {
      fail_at_offset(in.path(), at, "data byte " + hex_byte(b) + " before any status byte");
    } else {
      first = b; // running status: the status of the previous channel message
    }
    const int kind = status >> 4, channel = status & 0x0f;
    const bool one_data_byte = kind == 0xC || kind == 0xD; // program change, channel pressure
    const int second = one_data_byte ? 0 : data_byte(in, "a channel message's second data byte");
    if (kind == 0x9 && second > 0) {
      sounding.start(channel, first, t.notes.size());
      t.notes.push_back(MidiNote{tick, -1, channel, first, at, false});
    } else if (kind == 0x8 || kind == 0x9) { // a note-on of velocity 0 is a note-off
      if (const auto note = sounding.end(channel, first)) t.notes[*note].off = tick;
    } else if (kind == 0xC && t.first_program[static_cast<std::size_t>(channel)] < 0) {
      t.first_program[static_cast<std::size_t>(channel)] = first;
    }
  }
  sounding.end_all([&](std::size_t note) {
    t.notes[note].off = tick;
    t.notes[note].ended_by_track_end = true;
  });
  return t;
}

// Ticks to seconds through the tempo map (or the SMPTE frame rate).
class TickClock {
public:
  TickClock(int ticks_per_quarter, double smpte_ticks_per_second, std::vector<TempoEvent> tempos)
      : ticks_per_quarter_(ticks_per_quarter), smpte_ticks_per_second_(smpte_ticks_per_second) {
    std::stable_sort(tempos.begin(), tempos.end(),
                     [](const TempoEvent& a, const TempoEvent& b) { return a.tick < b.tick; });
    steps_.push_back(Step{0, 0.0, kDefaultMicrosecondsPerQuarter});
    for (const TempoEvent& e : tempos) {
      if (e.tick == steps_.back().tick) { // a later event at the same tick replaces it
        steps_.back().microseconds_per_quarter = e.microseconds_per_quarter;
        continue;
      }
      steps_.push_back(Step{e.tick, seconds(e.tick), e.microseconds_per_quarter});
    }
  }

  double seconds(std::int64_t tick) const {
    if (smpte_ticks_per_second_ > 0) return static_cast<double>(tick) / smpte_ticks_per_second_;
    const auto after = std::upper_bound(steps_.begin(), steps_.end(), tick,
                                        [](std::int64_t t, const Step& s) { return t < s.tick; });
    const Step& s = *(after - 1);
    return s.seconds + static_cast<double>(tick - s.tick) * s.microseconds_per_quarter * 1e-6 /
                           ticks_per_quarter_;
  }

  std::vector<TempoChange> tempo_map() const {
    std::vector<TempoChange> out;
    if (smpte_ticks_per_second_ > 0) return {TempoChange{}}; // times do not follow a tempo
    for (const Step& s : steps_) {
      const double bpm = 60e6 / s.microseconds_per_quarter;
      if (!out.empty() && out.back().bpm == bpm) continue;
      out.push_back(TempoChange{s.seconds, static_cast<double>(s.tick) / ticks_per_quarter_, bpm});
    }
    return out;
  }

private:
  struct Step {
    std::int64_t tick;
    double seconds; // at `tick`
    std::uint32_t microseconds_per_quarter;
  };
  int ticks_per_quarter_;
  double smpte_ticks_per_second_; // > 0: SMPTE division
  std::vector<Step> steps_;       // sorted by tick, steps_[0].tick == 0
};

// One Score track: the notes of an MTrk chunk (format 1) or of one channel (format 0).
struct MidiTrack {
  std::string name;
  int program = 0;
  std::vector<MidiNote> notes; // channel 10's left out
  std::size_t drum_notes = 0;
};

bool names_guitar(std::string name) {
  for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return name.find("guitar") != std::string::npos;
}

bool is_guitar(const MidiTrack& t) {
  return !t.notes.empty() &&
         ((t.program >= kFirstGuitarProgram && t.program <= kLastGuitarProgram) ||
          names_guitar(t.name));
}

std::vector<int> tuning_of(const MidiTrack& t) {
  if (t.notes.empty() && t.drum_notes > 0) return {}; // a drum track has no strings
  if (t.program >= kFirstBassProgram && t.program <= kLastBassProgram)
    return {kBassTuning.begin(), kBassTuning.end()};
  return {kStandardTuning.begin(), kStandardTuning.end()};
}

// The Score tracks of the chunks: programs from the chunk's own program changes on the track's
// channel, else from any chunk's.
std::vector<MidiTrack> score_tracks(int format, std::vector<TrackChunk>& chunks) {
  std::array<int, kChannels> any_program;
  any_program.fill(-1);
  for (const TrackChunk& c : chunks)
    for (int ch = 0; ch < kChannels; ++ch)
      if (any_program[ch] < 0) any_program[ch] = c.first_program[ch];
  const auto program = [&](const TrackChunk& c, int channel) {
    const int p = c.first_program[channel] >= 0 ? c.first_program[channel] : any_program[channel];
    return std::max(p, 0); // General MIDI starts every channel on program 0
  };
  const auto add = [](MidiTrack& t, const MidiNote& n) {
    if (n.channel == kDrumChannel)
      ++t.drum_notes;
    else
      t.notes.push_back(n);
  };
  std::vector<MidiTrack> tracks;
  if (format == 1) {
    for (TrackChunk& c : chunks) {
      MidiTrack t;
      t.name = std::move(c.name);
      for (const MidiNote& n : c.notes) add(t, n);
      if (!t.notes.empty()) t.program = program(c, t.notes.front().channel);
      tracks.push_back(std::move(t));
    }
    return tracks;
  }
  TrackChunk& c = chunks.front();
  std::array<int, kChannels> track_of_channel;
  track_of_channel.fill(-1);
  for (const MidiNote& n : c.notes) track_of_channel[n.channel] = 0;
  for (int ch = 0; ch < kChannels; ++ch) {
    if (track_of_channel[ch] < 0) continue;
    track_of_channel[ch] = static_cast<int>(tracks.size());
    MidiTrack t;
    t.name = (c.name.empty() ? "" : c.name + " ") + "channel " + std::to_string(ch + 1);
    t.program = program(c, ch);
    tracks.push_back(std::move(t));
  }
  for (const MidiNote& n : c.notes)
    add(tracks[static_cast<std::size_t>(track_of_channel[n.channel])], n);
  if (tracks.empty()) tracks.push_back(MidiTrack{c.name, 0, {}, 0});
  return tracks;
}

std::string track_label(const std::vector<MidiTrack>& tracks, std::size_t i) {
  return "track " + std::to_string(i) +
         (tracks[i].name.empty() ? "" : " \"" + tracks[i].name + "\"");
}

} // namespace

Score read_midi(const std::string& path, const Bytes& bytes, const ReadOptions& options) {
  const auto warn = [&](const std::string& message) {
    if (options.warnings) options.warnings->push_back(message);
  };
  ByteCursor in(path, bytes.data(), bytes.size());
  if (bytes.size() < 4 || in.text(4, "the header") != "MThd")
    fail_at_offset(path, 0, "not a Standard MIDI File (it does not start with \"MThd\")");
  const std::uint32_t header_length = in.u32be("the header length");
  if (header_length < 6)
    fail_at_offset(path, 4, "header length " + std::to_string(header_length) + " is under 6 bytes");
  if (header_length > in.remaining())
    fail_at_offset(path, 4,
                   "header length " + std::to_string(header_length) +
                       " runs past the end of the file (" + std::to_string(in.remaining()) +
                       " bytes left)");
  const int format = in.u16be("the MIDI format");
  const int track_count = in.u16be("the track count");
  const std::uint16_t division = in.u16be("the division");
  in.skip(header_length - 6, "the rest of the header");
  if (format == 2)
    fail_at_offset(path, 8, "MIDI format 2 (independent sequences) is not supported, only 0 and 1");
  if (format > 2) fail_at_offset(path, 8, "MIDI format " + std::to_string(format) + " is unknown");
  if (format == 0 && track_count != 1)
    fail_at_offset(
        path, 10, "a format 0 file has one track, this header says " + std::to_string(track_count));
  int ticks_per_quarter = division;
  double smpte_ticks_per_second = 0;
  if (division & 0x8000u) {
    const int frames = -static_cast<int>(static_cast<std::int8_t>(division >> 8));
    const int ticks_per_frame = division & 0xff;
    if ((frames != 24 && frames != 25 && frames != 29 && frames != 30) || ticks_per_frame == 0)
      fail_at_offset(path, 12,
                     "SMPTE division of " + std::to_string(frames) + " frames per second and " +
                         std::to_string(ticks_per_frame) +
                         " ticks per frame (frames: 24, 25, 29 or 30; ticks: 1 or more)");
    smpte_ticks_per_second = (frames == 29 ? 30000.0 / 1001.0 : frames) * ticks_per_frame;
  } else if (division == 0) {
    fail_at_offset(path, 12, "division of 0 ticks per quarter note");
  }

  std::vector<TrackChunk> chunks;
  std::vector<TempoEvent> tempos;
  SoundingNotes sounding;
  while (in.remaining() > 0) {
    if (in.remaining() < 8) {
      warn(std::to_string(in.remaining()) + " bytes after the last chunk are not a chunk; skipped");
      break;
    }
    const std::size_t at = in.position();
    const std::string type = in.text(4, "a chunk type");
    const std::uint32_t length = in.u32be("a chunk length");
    if (length > in.remaining())
      fail_at_offset(path, at + 4,
                     "chunk \"" + type + "\" of " + std::to_string(length) +
                         " bytes runs past the end of the file (" + std::to_string(in.remaining()) +
                         " bytes left)");
    if (type == "MTrk") {
      ByteCursor chunk(path, bytes.data(), in.position(), in.position() + length,
                       "its track chunk");
      chunks.push_back(read_track_chunk(chunk, tempos, sounding));
    } else {
      warn("offset " + std::to_string(at) + ": chunk \"" + type + "\" is not a track; skipped");
    }
    in.skip(length, "a chunk");
  }
  if (chunks.size() < static_cast<std::size_t>(track_count))
    fail_at_offset(path, bytes.size(),
                   "the header announces " + std::to_string(track_count) +
                       " tracks, the file ends after " + std::to_string(chunks.size()));
  if (chunks.size() > static_cast<std::size_t>(track_count))
    warn("the header announces " + std::to_string(track_count) + " tracks; all " +
         std::to_string(chunks.size()) + " in the file are read");
  if (chunks.empty()) fail_at_offset(path, bytes.size(), "no track in the file");

  const TickClock clock(ticks_per_quarter, smpte_ticks_per_second, std::move(tempos));
  std::vector<MidiTrack> tracks = score_tracks(format, chunks);

  // The track to read: the one asked for, else the first guitar, else the first with notes.
  std::size_t read = tracks.size();
  if (options.track >= 0) {
    read = static_cast<std::size_t>(options.track); // reader.cpp refuses a track not in the file
  } else {
    read = static_cast<std::size_t>(std::find_if(tracks.begin(), tracks.end(), is_guitar) -
                                    tracks.begin());
    std::string choice = " (the first guitar track)";
    if (read == tracks.size()) {
      read = static_cast<std::size_t>(
          std::find_if(tracks.begin(), tracks.end(),
                       [](const MidiTrack& t) { return !t.notes.empty(); }) -
          tracks.begin());
      choice = ", no track has a guitar program (24-31) or \"guitar\" in its name";
    }
    std::size_t others = 0, other_notes = 0;
    for (std::size_t i = 0; i < tracks.size(); ++i) {
      const std::size_t notes = tracks[i].notes.size() + tracks[i].drum_notes;
      if (i != read && notes > 0) ++others, other_notes += notes;
    }
    if (read < tracks.size() && (others > 0 || !is_guitar(tracks[read])))
      warn("read " + track_label(tracks, read) + choice +
           (others == 0 ? std::string()
                        : "; " + std::to_string(others) + " other track" +
                              (others == 1 ? "" : "s") + " with " + std::to_string(other_notes) +
                              " notes not read (--track N reads track N)"));
  }

  Score score;
  for (const MidiTrack& t : tracks) {
    score.track_names.push_back(t.name);
    score.track_tunings.push_back(tuning_of(t));
  }
  if (read >= tracks.size()) return score;
  const MidiTrack& t = tracks[read];
  if (!score.track_tunings[read].empty()) score.tuning = score.track_tunings[read];
  score.tempo_map = clock.tempo_map();
  std::size_t unended = 0;
  for (const MidiNote& m : t.notes) {
    Note n;
    n.string = 0;
    n.fret = 0;
    n.pitch = m.key;
    n.track = static_cast<int>(read);
    n.onset = clock.seconds(m.on);
    n.duration = clock.seconds(m.off) - n.onset;
    if (!(n.onset + n.duration <= kMaxSeconds))
      fail_at_offset(path, m.offset,
                     "this note ends " + seconds_text(n.onset + n.duration) + " s in, past the " +
                         seconds_text(kMaxSeconds) + " s a score may last");
    unended += m.ended_by_track_end;
    score.notes.push_back(n);
  }
  if (unended > 0)
    warn(track_label(tracks, read) + ": " + std::to_string(unended) + " note" +
         (unended == 1 ? "" : "s") + " without a note-off end at the end of the track");
  if (t.drum_notes > 0)
    warn(track_label(tracks, read) + ": " + std::to_string(t.drum_notes) +
         " notes on channel 10 (drums) are not read");
  return score;
}

} // namespace frethand::io
