// MIDI reader: the fixtures of tests/fixtures/io/midi (make_midi.py, which also holds their notes
// and the malformed files' errors for tests/midi_test.py): tracks, the default track, tunings,
// tempo map, warnings, pitch-only notes downstream, detection.
#include <doctest/doctest.h>

#include <frethand/io/reader.hpp>
#include <frethand/plan/fingering.hpp>
#include <frethand/plan/goals.hpp>
#include <frethand/plan/played_order.hpp>

#include <string>
#include <vector>

using namespace frethand;

namespace {
const std::string kDir = FRETHAND_FIXTURE_DIR "/io/midi/";

struct Read {
  Score score;
  std::vector<std::string> warnings;
};
Read read(const std::string& name, int track = -1) {
  Read r;
  io::ReadOptions options;
  options.track = track;
  options.warnings = &r.warnings;
  r.score = io::read_score(kDir + name, options);
  return r;
}
std::vector<int> pitches(const Score& s) {
  std::vector<int> out;
  for (const Note& n : s.notes) out.push_back(n.pitch);
  return out;
}
} // namespace

TEST_CASE("midi: format 0 is split by channel, the guitar program is read, drums never") {
  const Read r = read("format0.mid");
  CHECK(r.score.track_names ==
        std::vector<std::string>{"Song channel 1", "Song channel 3", "Song channel 10"});
  REQUIRE(r.score.track_tunings.size() == 3);
  CHECK(r.score.track_tunings[0].size() == 6);
  CHECK(r.score.track_tunings[2].empty()); // the drum channel has no strings
  CHECK(pitches(r.score) == std::vector<int>{40, 47, 52});
  for (const Note& n : r.score.notes) {
    CHECK(n.track == 1);
    CHECK(n.string == 0);
    CHECK(n.fret == 0);
    CHECK_FALSE(n.has_tab());
    CHECK_FALSE(n.is_fretting_goal());
    CHECK(n.bar == -1);
  }
  CHECK(r.score.notes[1].onset == doctest::Approx(0.3)); // 240 ticks of 480 at 100 BPM
  CHECK(r.score.initial_bpm() == doctest::Approx(100));
  CHECK(r.warnings == std::vector<std::string>{
                          "read track 1 \"Song channel 3\" (the first guitar track); 2 other "
                          "tracks with 4 notes not read (--track N reads track N)"});
  // The drum track asked for by --track: no notes, and a warning says why.
  const Read drums = read("format0.mid", 2);
  CHECK(drums.score.notes.empty());
  CHECK(drums.warnings ==
        std::vector<std::string>{"track 2 \"Song channel 10\": 2 notes on channel 10 (drums) are "
                                 "not read"});
  CHECK(pitches(read("format0.mid", 0).score) == std::vector<int>{60, 62});
}

TEST_CASE("midi: format 1 keeps every chunk as a track and reads the tempo map") {
  const Read r = read("format1_tempo.mid");
  CHECK(r.score.track_names == std::vector<std::string>{"Conductor", "Piano", "Lead"});
  CHECK(pitches(r.score) == std::vector<int>{64, 59, 55, 50, 45});
  REQUIRE(r.score.tempo_map.size() == 3);
  CHECK(r.score.tempo_map[1].quarter_position == 2);
  CHECK(r.score.tempo_map[1].time == doctest::Approx(1.0));
  CHECK(r.score.tempo_map[1].bpm == doctest::Approx(90).epsilon(1e-6));
  CHECK(r.score.tempo_map[2].quarter_position == 5);
  CHECK(r.score.tempo_map[2].time == doctest::Approx(3.0).epsilon(1e-6));
  CHECK(r.score.tempo_map[2].bpm == 150);
  // A note across a tempo change: 960 ticks at 120 BPM, then 960 at 90.
  CHECK(r.score.notes[1].duration == doctest::Approx(0.5 + 2.0 / 3).epsilon(1e-6));
  CHECK(read("format1_tempo.mid", 0).score.notes.empty()); // the conductor track
  CHECK(read("format1_tempo.mid", 1).warnings.empty());
  // Played order leaves a score without bars as it is.
  CHECK(played_order(r.score).notes.size() == r.score.notes.size());
}

TEST_CASE("midi: without a guitar the first track with notes; a drum track named guitar is none") {
  const Read r = read("drums.mid");
  CHECK(pitches(r.score) == std::vector<int>{67, 69});
  CHECK(r.warnings ==
        std::vector<std::string>{"read track 1 \"Melody\", no track has a guitar program (24-31) "
                                 "or \"guitar\" in its name; 1 other track with 2 notes not read "
                                 "(--track N reads track N)"});
}

TEST_CASE("midi: same-pitch notes pair first in, first out; a note never ended ends the track") {
  const Read r = read("overlap.mid");
  REQUIRE(r.score.notes.size() == 5);
  // Sorted by onset, then as merged: (0 s, 52) 1 s, (0 s, 57) 0.5 s, (0.5 s, 52) 1 s, ...
  CHECK(r.score.notes[0].pitch == 52);
  CHECK(r.score.notes[0].duration == doctest::Approx(1.0));
  CHECK(r.score.notes[2].pitch == 52);
  CHECK(r.score.notes[2].onset == doctest::Approx(0.5));
  CHECK(r.score.notes[2].duration == doctest::Approx(1.0));
  CHECK(r.score.notes[3].pitch == 57);
  CHECK(r.score.notes[3].duration == doctest::Approx(0.5)); // written note-on first at 0.5 s
  CHECK(r.score.notes[4].pitch == 64);
  CHECK(r.score.notes[4].duration == doctest::Approx(1.0)); // to the end of the track at 2 s
  CHECK(r.warnings ==
        std::vector<std::string>{"track 0: 1 note without a note-off end at the end of the track"});
}

TEST_CASE("midi: pitch-only notes are no goals and plan no fingering") {
  const Score s = read("running_status.mid").score;
  REQUIRE(s.notes.size() == 5);
  CHECK(s.notes_without_tab() == 5);
  CHECK(goals_at(s, 0.1).empty());
  CHECK(plan_fingering(s).events.empty());
}

TEST_CASE("midi: SMPTE time, a bass program's tuning, detection") {
  const Score smpte = read("smpte.mid").score;
  REQUIRE(smpte.notes.size() == 3);
  CHECK(smpte.notes[2].onset == doctest::Approx(1.25));
  CHECK(smpte.notes[2].duration == doctest::Approx(1.75));

  // Format 0, channel 1 on program 33 (fingered bass), one note: a 4-string bass tuning.
  const std::vector<std::uint8_t> bass = {
      'M', 'T', 'h', 'd', 0,    0,  0, 6,    0,  0,   0,    1,    0,  96, 'M', 'T',  'r',  'k', 0,
      0,   0,   15,  0,   0xC0, 33, 0, 0x90, 28, 100, 0x60, 0x80, 28, 0,  0,   0xFF, 0x2F, 0};
  const Score b = io::read_score_from_bytes("bass.bin", bass);
  CHECK(b.tuning == std::vector<int>{43, 38, 33, 28});
  REQUIRE(b.notes.size() == 1);
  CHECK(b.notes[0].pitch == 28);
  CHECK(b.notes[0].duration == doctest::Approx(0.5));

  CHECK(io::detect_format("a.bin", bass) == io::Format::midi);
  CHECK(io::detect_format("a.MID", {'x'}) == io::Format::midi);
  CHECK(io::detect_format("a.midi", {'x'}) == io::Format::midi);
  CHECK(std::string(io::format_name(io::Format::midi)) == "midi");
}
