// Tab writers (io/tab_writer.hpp): what they write reads back through our own readers with the
// same notes; the note values they split lengths into (src/io/tab_layout.hpp). alphaTab reads
// the same files back in tests/alphatab/tab_roundtrip.py.
#include "tab_layout.hpp"

#include <frethand/io/reader.hpp>
#include <frethand/io/tab_writer.hpp>

#include <doctest/doctest.h>

#include <algorithm>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

using namespace frethand;

namespace {

Note tab_note(int string, int fret, double onset, double duration) {
  Note n;
  std::tie(n.string, n.fret, n.onset, n.duration) = std::make_tuple(string, fret, onset, duration);
  return n;
}

Score read_back(const std::string& text, const std::string& name) {
  return io::read_score_from_bytes(name, std::vector<std::uint8_t>(text.begin(), text.end()));
}

std::vector<Note> sorted(std::vector<Note> notes) {
  std::sort(notes.begin(), notes.end(), [](const Note& a, const Note& b) {
    return std::tie(a.onset, a.string, a.fret) < std::tie(b.onset, b.string, b.fret);
  });
  return notes;
}

void check_same(const Score& written, const Score& read, bool durations) {
  const std::vector<Note> a = sorted(written.notes), b = sorted(read.notes);
  REQUIRE(a.size() == b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    CAPTURE(i);
    CHECK(a[i].string == b[i].string);
    CHECK(a[i].fret == b[i].fret);
    CHECK(a[i].onset == doctest::Approx(b[i].onset).epsilon(1e-9));
    if (durations) CHECK(a[i].duration == doctest::Approx(b[i].duration).epsilon(1e-9));
    CHECK(has(a[i].techniques, Technique::dead_note) == has(b[i].techniques, Technique::dead_note));
  }
}

// Two voices, triplets, a quintuplet, a note tied over the bar line, a dead note, a chord and a
// tempo change in the second bar: 90 BPM (2/3 s a quarter), then 120 BPM (1/2 s).
Score music() {
  Score s;
  s.tempo_map = {TempoChange{0, 0, 90}, TempoChange{4 * 2.0 / 3, 4, 120}};
  const double q = 2.0 / 3;
  s.notes.push_back(tab_note(6, 3, 0, 4 * q)); // a held bass: the second voice
  for (int i = 0; i < 3; ++i) s.notes.push_back(tab_note(2, 1 + i, i * q / 3, q / 3)); // triplet
  for (int i = 0; i < 5; ++i)
    s.notes.push_back(tab_note(1, 5 + i, q + i * q / 5, q / 5)); // a quintuplet of sixteenths
  s.notes.push_back(tab_note(3, 2, 2 * q, q));                   // a quarter, dead
  s.notes.back().techniques = Technique::dead_note;
  s.notes.push_back(tab_note(2, 12, 3 * q, q + 0.5));  // over the bar line into 120 BPM
  s.notes.push_back(tab_note(4, 2, 4 * q + 0.5, 1.5)); // a chord of dotted halves
  s.notes.push_back(tab_note(5, 0, 4 * q + 0.5, 1.5));
  s.sort_notes();
  return s;
}

} // namespace

TEST_CASE("tab writers: MusicXML and alphaTex read back with the same notes") {
  const Score s = music();
  io::TabWriteWarnings warnings;
  check_same(s, read_back(io::write_musicxml_tab(s, {}, &warnings), "music.musicxml"), true);
  check_same(s, read_back(io::write_alphatex(s, {}, &warnings), "music.atex"), true);
  CHECK(warnings.empty());
  const std::string xml = io::write_musicxml_tab(s);
  CHECK(xml.find("<actual-notes>5</actual-notes>") != std::string::npos);
  CHECK(xml.find("<tie type=\"start\"/>") != std::string::npos);
  CHECK(xml.find("<backup>") != std::string::npos);
  CHECK(xml.find("<notehead>x</notehead>") != std::string::npos);
  CHECK(xml.find("<sound tempo=\"120\"/>") != std::string::npos);
}

TEST_CASE("tab writers: a capo is written, the frets from it, and read back") {
  Score s = music();
  s.track_capos = {2};
  for (const auto& [name, text] :
       {std::pair<std::string, std::string>{"music.musicxml", io::write_musicxml_tab(s)},
        {"music.atex", io::write_alphatex(s)},
        {"music.txt", io::write_ascii_tab(s)}}) {
    INFO(name);
    const Score back = read_back(text, name);
    CHECK(back.track_capos == std::vector<int>{2});
    if (name != "music.txt") check_same(s, back, true); // ASCII tab: its own timing rule
    // Every pitch sounds two semitones above its string and fret (MusicXML: its <pitch>).
    for (const Note& n : back.notes)
      CHECK(n.pitch == s.tuning[static_cast<std::size_t>(n.string - 1)] + 2 + n.fret);
  }
  CHECK(io::write_musicxml_tab(s).find("<capo>2</capo>") != std::string::npos);
  CHECK(io::write_alphatex(s).find("\\capo 2\n") != std::string::npos);
  CHECK(io::write_ascii_tab(s).find("\nCapo: 2\n") != std::string::npos);
}

TEST_CASE("tab writers: ASCII tab keeps strings, frets and onsets, one column a sixteenth") {
  Score s;
  s.tempo_map = {TempoChange{0, 0, 100}};
  const double sixteenth = 60.0 / 100 / 4;
  // Legato notes, a chord, two-digit frets three sixteenths apart on one string.
  const std::vector<std::tuple<int, int, int>> at = {{0, 1, 0},  {2, 2, 3},  {4, 3, 2}, {4, 5, 3},
                                                     {6, 1, 10}, {9, 1, 12}, {12, 6, 0}};
  for (std::size_t i = 0; i < at.size(); ++i) {
    const auto [column, string, fret] = at[i];
    const int next = i + 1 < at.size() ? std::get<0>(at[i + 1]) : 16;
    const int end = next == column ? std::get<0>(at[i + 2]) : next;
    s.notes.push_back(tab_note(string, fret, column * sixteenth, (end - column) * sixteenth));
  }
  s.sort_notes();
  io::TabWriteWarnings warnings;
  const std::string text = io::write_ascii_tab(s, {}, &warnings);
  CHECK(warnings.empty());
  CHECK(text.rfind("Tempo: 100\n", 0) == 0); // every onset on a sixteenth: one column each
  CHECK(text.find("e|0-----10-12") != std::string::npos);
  check_same(s, read_back(text, "music.txt"), true);
  // Sixteenths on one string need two columns each: the Tempo line doubles, the times stay.
  Score fast;
  fast.tempo_map = s.tempo_map;
  for (int i = 0; i < 4; ++i) fast.notes.push_back(tab_note(1, i, i * sixteenth, sixteenth));
  const std::string doubled = io::write_ascii_tab(fast);
  CHECK(doubled.rfind("Tempo: 200", 0) == 0);
  check_same(fast, read_back(doubled, "fast.txt"), false);
}

TEST_CASE("tab writers: lengths as note values; bad notes are errors") {
  io::layout::ValueTable values;
  const auto lengths = [&](long ticks) {
    std::vector<long> out;
    for (const io::layout::Value& v : values.of(ticks)) out.push_back(v.ticks);
    return out;
  };
  CHECK(lengths(1440) == std::vector<long>{1440}); // a dotted quarter
  CHECK(values.of(1440).front().dots == 1);
  CHECK(values.of(320).front().tuplet == 3);               // a triplet eighth
  CHECK(values.of(192).front().tuplet == 5);               // a quintuplet sixteenth
  CHECK(values.of(7 * 240).front().dots == 2);             // seven sixteenths: double-dotted
  CHECK(lengths(9 * 240) == std::vector<long>{1920, 240}); // nine: a half tied to a sixteenth
  CHECK(values.of(7).empty());
  Score s = music();
  s.notes[0].string = 0; // a pitch-only note has no place on the staff yet
  CHECK_THROWS_AS(io::write_alphatex(s), std::invalid_argument);
  s.notes[0].string = 9;
  CHECK_THROWS_AS(io::write_musicxml_tab(s), std::invalid_argument);
}
