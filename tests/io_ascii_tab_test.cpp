// ASCII tab reader against hand-written tabs (tests/fixtures/io/ascii) and the timing rule of
// docs/ascii_tab.md: one column = one sixteenth, bar-line columns take no time, a note lasts until
// the next column where a note starts. Expected values are worked out by hand from the files.
#include <doctest/doctest.h>

#include <frethand/io/reader.hpp>
#include <frethand/plan/played_order.hpp>

#include <string>

using namespace frethand;

namespace {
const std::string dir = FRETHAND_FIXTURE_DIR "/io/ascii/";

// As played: a block marked "x3" is a repeat of its bar (played_order.hpp).
Score read(const std::string& name, double bpm = 0) {
  io::ReadOptions o;
  o.tempo_bpm = bpm;
  return played_order(io::read_score(dir + name, o));
}

// One expected note: string, fret, onset and duration in sixteenths, techniques.
struct Expect {
  int string, fret;
  double start, length;
  Technique techniques = Technique::none;
};

void check_note(const Note& n, int string, int fret, double onset, double duration,
                Technique t = Technique::none) {
  CAPTURE(string);
  CAPTURE(fret);
  CAPTURE(onset);
  CHECK(n.string == string);
  CHECK(n.fret == fret);
  CHECK(n.onset == doctest::Approx(onset));
  CHECK(n.duration == doctest::Approx(duration));
  CHECK(n.techniques == t);
  CHECK_FALSE(n.finger.has_value());
}
// Checks notes[first], notes[first + 1], ... against `expected` (times in sixteenths of `q` s).
void check_notes(const Score& s, std::size_t first, double q,
                 std::initializer_list<Expect> expected) {
  REQUIRE(s.notes.size() >= first + expected.size());
  for (const Expect& e : expected)
    check_note(s.notes[first++], e.string, e.fret, e.start * q, e.length * q, e.techniques);
}
} // namespace

TEST_CASE("ascii tab: techniques on the top string, 120 BPM default (a sixteenth = 0.125 s)") {
  const Score s = read("techniques.tab");
  CHECK(s.tuning == std::vector<int>{64, 59, 55, 50, 45, 40});
  CHECK(s.initial_bpm() == 120);
  REQUIRE(s.notes.size() == 9);
  const double q = 0.125;
  check_notes(s, 0, q,
              {
                  {1, 5, 1, 2, Technique::hammer_on},
                  {1, 7, 3, 2, Technique::pull_off},
                  {1, 5, 5, 4},
                  {1, 7, 9, 5}, // (7): ghost note, read as a note
                  {1, 12, 14, 5, Technique::harmonic},
                  {1, 7, 19, 4, Technique::vibrato},
                  {1, 0, 23, 4, Technique::dead_note},
              });
  CHECK_FALSE(s.notes[6].is_fretting_goal());
  check_notes(s, 7, q,
              {
                  {1, 5, 27, 3, Technique::slide_in_below},
                  {1, 7, 30, 4, Technique::slide_out_down},
              });
}

TEST_CASE("ascii tab: chords, bars, multi-digit frets, bends, tempo line and a repeated block") {
  const Score s = read("two_blocks_repeat.tab"); // "Tempo: 100": a sixteenth = 0.15 s
  CHECK(s.initial_bpm() == 100);
  REQUIRE(s.notes.size() == 2 * 15 + 5);
  const double q = 0.15;
  // Block 1 (24 sixteenths, bar lines take none), twice; the first chord at column 1.
  check_notes(s, 0, q,
              {
                  {3, 0, 1, 2},
                  {4, 2, 1, 2},
                  {5, 3, 1, 2},
              });
  // Second bar: "3h5p3" on B, "7b9r7" on A (bend up a full step and back, one note), x on E.
  check_notes(s, 9, q,
              {
                  {2, 3, 14, 2, Technique::hammer_on},
                  {2, 5, 16, 2, Technique::pull_off},
                  {5, 7, 16, 2, Technique::bend},
              });
  REQUIRE(s.notes[11].bend.size() == 3);
  CHECK(s.notes[11].bend[1].position == doctest::Approx(0.5));
  CHECK(s.notes[11].bend[1].semitones == doctest::Approx(2));
  CHECK(s.notes[11].bend[2].semitones == doctest::Approx(0));
  check_notes(s, 13, q,
              {
                  {6, 0, 18, 2, Technique::dead_note},
              });
  // The repeat starts 24 sixteenths later with the same notes, from the same written bar.
  for (int i = 0; i < 15; ++i) {
    CHECK(s.notes[15 + i].bar == 0);
    CHECK(s.notes[15 + i].onset == doctest::Approx(s.notes[i].onset + 24 * q));
    CHECK(s.notes[15 + i].fret == s.notes[i].fret);
  }
  // Block 2 at 48 sixteenths: a three-string chord of two-digit frets, then a slide 15/17.
  check_notes(s, 30, q,
              {
                  {1, 12, 50, 4},
                  {2, 13, 50, 4},
                  {3, 12, 50, 4},
                  {1, 15, 54, 3, Technique::slide_legato},
                  {1, 17, 57, 4},
              });
}

TEST_CASE("ascii tab: as written, each block is one bar, a repeated block a repeat of it") {
  const Score s = io::read_score(dir + "two_blocks_repeat.tab");
  REQUIRE(s.bars.size() == 2);
  CHECK(s.bars[0].repeat_start);
  CHECK(s.bars[0].repeat_count == 2);
  CHECK(s.bars[0].quarters == 6); // 24 sixteenths
  CHECK(s.bars[1].quarter_position == 6);
  CHECK(s.bars[1].repeat_count == 0);
  REQUIRE(s.notes.size() == 15 + 5);
  CHECK(s.notes.back().bar == 1);
  CHECK(s.notes.back().onset == doctest::Approx(33 * 0.15)); // 24 sixteenths earlier than played
}

TEST_CASE("ascii tab: --tempo wins over the tempo line and scales every time") {
  const Score slow = read("two_blocks_repeat.tab", 50);
  const Score fast = read("two_blocks_repeat.tab");
  REQUIRE(slow.notes.size() == fast.notes.size());
  CHECK(slow.initial_bpm() == 50);
  for (std::size_t i = 0; i < slow.notes.size(); ++i) {
    CHECK(slow.notes[i].onset == doctest::Approx(2 * fast.notes[i].onset));
    CHECK(slow.notes[i].duration == doctest::Approx(2 * fast.notes[i].duration));
  }
}

TEST_CASE("ascii tab: tuning from labels (drop D), slides between notes") {
  const Score s = read("labels_drop_d.tab");
  CHECK(s.tuning == std::vector<int>{64, 59, 55, 50, 45, 38});
  REQUIRE(s.notes.size() == 7);
  const double q = 0.125;
  check_notes(s, 0, q,
              {
                  {6, 0, 0, 2},
                  {6, 3, 2, 2},
                  {5, 0, 4, 2},
                  {6, 3, 6, 2},
                  {4, 0, 8, 4},
                  {5, 5, 12, 2, Technique::slide_legato},
                  {5, 7, 14, 2},
              });
}

TEST_CASE("ascii tab: seven unlabelled lines get the 7-string tuning; (x3) repeats the block") {
  const Score s = read("seven_string.txt");
  CHECK(s.tuning == std::vector<int>{64, 59, 55, 50, 45, 40, 35});
  REQUIRE(s.notes.size() == 6);
  for (int r = 0; r < 3; ++r) {
    check_note(s.notes[2 * r], 7, 0, (1 + 8 * r) * 0.125, 4 * 0.125);
    check_note(s.notes[2 * r + 1], 6, 2, (5 + 8 * r) * 0.125, 3 * 0.125);
  }
}

TEST_CASE("ascii tab: a capo line puts the capo at its fret; the frets count from it") {
  const Score s = read("capo.tab");
  CHECK(s.track_capos == std::vector<int>{2});
  REQUIRE(s.notes.size() == 4);
  CHECK(s.notes[0].fret == 0);
  CHECK(s.notes[0].pitch == 42); // the low E string open under the capo: F#2
  CHECK(s.notes[1].pitch == 59 + 2 + 3);
  const auto capo_of = [](const std::string& line) {
    const std::string text = line + "\ne|-0-|\nB|---|\nG|---|\nD|---|\nA|---|\nE|---|\n";
    const Score t =
        io::read_score_from_bytes("capo.txt", std::vector<std::uint8_t>(text.begin(), text.end()));
    return t.track_capos.empty() ? -1 : t.track_capos[0];
  };
  CHECK(capo_of("CAPO 5") == 5);
  CHECK(capo_of("Capo: none") == -1);
  CHECK(capo_of("Capodastro 3") == -1); // another word
  CHECK(capo_of("Da capo 3") == -1);    // not at the line's start
  CHECK_THROWS_WITH_AS(capo_of("Capo: 40"), "capo.txt:1:7: a capo at fret 40: frets are 0..36",
                       io::ParseError);
}

TEST_CASE("ascii tab: errors name the file, line and column") {
  CHECK_THROWS_WITH_AS(read("mismatch.tab"),
                       (dir + "mismatch.tab:8:1: staff block has 4 lines, the first had 6").c_str(),
                       io::ParseError);
  CHECK_THROWS_WITH_AS(
      read("no_tab.txt"),
      (dir + "no_tab.txt:1:1: no tab staff found (expected 4 to 12 lines like 'e|---0---|')")
          .c_str(),
      io::ParseError);
}

TEST_CASE("ascii tab: detected by content without an extension hint") {
  const std::string tab = "e|-0-|\nB|-1-|\nG|-0-|\nD|-2-|\nA|-3-|\nE|---|\n";
  const std::vector<std::uint8_t> bytes(tab.begin(), tab.end());
  CHECK(io::detect_format("pasted", bytes) == io::Format::ascii_tab);
  CHECK(io::read_score_from_bytes("pasted", bytes).notes.size() == 5);
}
