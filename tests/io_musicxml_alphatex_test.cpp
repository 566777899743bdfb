// MusicXML and alphaTex behaviour that the alphaTab comparison (tests/alphatab) cannot check:
// the thumb written T, timewise scores, --track with per-track tunings, .mxl container errors,
// error positions, measure repeats read by the schema, pitch-only parts (ties on transposed
// staves, a TAB staff that comes late). Note positions and timing of both formats are checked
// against alphaTab there.
#include <doctest/doctest.h>

#include <frethand/core/fretboard.hpp>
#include <frethand/io/reader.hpp>
#include <frethand/plan/goals.hpp>

#include <string>

using namespace frethand;

namespace {
std::vector<std::uint8_t> bytes(const std::string& s) { return {s.begin(), s.end()}; }
Score read_text(const std::string& name, const std::string& text, int track = -1) {
  io::ReadOptions o;
  o.track = track;
  return io::read_score_from_bytes(name, bytes(text), o);
}
std::string error_of(const std::string& name, const std::string& text) {
  try {
    read_text(name, text);
  } catch (const io::ParseError& e) {
    return e.what();
  }
  return "";
}

const std::string kTab =
    "<attributes><divisions>2</divisions><clef><sign>TAB</sign></clef><staff-details>"
    "<staff-lines>4</staff-lines>"
    "<staff-tuning "
    "line=\"1\"><tuning-step>E</tuning-step><tuning-octave>1</tuning-octave></staff-tuning>"
    "<staff-tuning "
    "line=\"2\"><tuning-step>A</tuning-step><tuning-octave>1</tuning-octave></staff-tuning>"
    "<staff-tuning "
    "line=\"3\"><tuning-step>D</tuning-step><tuning-octave>2</tuning-octave></staff-tuning>"
    "<staff-tuning "
    "line=\"4\"><tuning-step>G</tuning-step><tuning-octave>2</tuning-octave></staff-tuning>"
    "</staff-details></attributes>";
std::string tab_note(int string, int fret, const std::string& extra = "") {
  return "<note><pitch><step>C</step><octave>3</octave></pitch><duration>2</"
         "duration><type>quarter</type>"
         "<notations><technical>" +
         extra + "<string>" + std::to_string(string) + "</string><fret>" + std::to_string(fret) +
         "</fret></technical></notations></note>";
}
} // namespace

TEST_CASE("musicxml: timewise score, 4-string bass tuning, thumb written T, measure-level tempo") {
  const std::string xml =
      "<?xml version=\"1.0\"?><score-timewise><part-list><score-part id=\"B\"><part-name>Bass"
      "</part-name></score-part></part-list>"
      "<measure number=\"1\"><part id=\"B\">" +
      kTab + "<sound tempo=\"60\"/>" + tab_note(4, 0) + tab_note(3, 2, "<fingering>T</fingering>") +
      "</part></measure>"
      "<measure number=\"2\"><part id=\"B\">" +
      tab_note(1, 5, "<fingering>4</fingering>") + "</part></measure></score-timewise>";
  const Score s = read_text("bass.musicxml", xml);
  CHECK(s.tuning == std::vector<int>{43, 38, 33, 28}); // G2 D2 A1 E1, string 1 first
  CHECK(s.track_names == std::vector<std::string>{"Bass"});
  CHECK(s.initial_bpm() == 60);
  REQUIRE(s.notes.size() == 3);
  CHECK(s.notes[0].onset == 0);
  CHECK(s.notes[1].onset == doctest::Approx(1.0));
  CHECK(s.notes[1].finger == 0);                   // T = thumb
  CHECK(s.notes[2].onset == doctest::Approx(4.0)); // measure 2 after a 4/4 bar at 60 BPM
  CHECK(s.notes[2].finger == 4);
  CHECK(s.notes[2].string == 1);
}

TEST_CASE("musicxml: --track keeps one part and its tuning") {
  const std::string guitar =
      "<attributes><divisions>1</divisions><staff-details><staff-lines>6</staff-lines>"
      "<staff-tuning "
      "line=\"1\"><tuning-step>D</tuning-step><tuning-octave>2</tuning-octave></staff-tuning>"
      "<staff-tuning "
      "line=\"2\"><tuning-step>A</tuning-step><tuning-octave>2</tuning-octave></staff-tuning>"
      "<staff-tuning "
      "line=\"3\"><tuning-step>D</tuning-step><tuning-octave>3</tuning-octave></staff-tuning>"
      "<staff-tuning "
      "line=\"4\"><tuning-step>G</tuning-step><tuning-octave>3</tuning-octave></staff-tuning>"
      "<staff-tuning "
      "line=\"5\"><tuning-step>B</tuning-step><tuning-octave>3</tuning-octave></staff-tuning>"
      "<staff-tuning "
      "line=\"6\"><tuning-step>E</tuning-step><tuning-octave>4</tuning-octave></staff-tuning>"
      "</staff-details></attributes>";
  const std::string xml = "<score-partwise><part id=\"P1\"><measure>" + kTab + tab_note(1, 1) +
                          "</measure></part><part id=\"P2\"><measure>" + guitar + tab_note(6, 3) +
                          tab_note(6, 5) + "</measure></part></score-partwise>";
  const Score all = read_text("two.xml", xml);
  CHECK(all.notes.size() == 3);
  CHECK(all.tuning.size() == 4); // the first stringed track's
  const Score second = read_text("two.xml", xml, 1);
  REQUIRE(second.notes.size() == 2);
  CHECK(second.tuning == std::vector<int>{64, 59, 55, 50, 45, 38});
  CHECK(second.notes[0].track == 1);
  CHECK_THROWS_WITH_AS(read_text("two.xml", xml, 2),
                       "two.xml: offset 0: --track 2 does not exist (the file has 2 tracks)",
                       io::ParseError);
}

TEST_CASE("musicxml: errors carry the line and column") {
  CHECK(error_of("bad.xml", "<score-partwise>\n  <part id=\"P1\">\n  <measure>") ==
        "bad.xml:3:11: Start-end tags mismatch");
  CHECK(error_of("bad.xml", "<score-partwise><part id=\"P1\"><measure>" + kTab + "\n" +
                                tab_note(5, 1) + "</measure></part></score-partwise>")
            .rfind("bad.xml:2:", 0) == 0); // string 5 on a 4-string staff
  CHECK(error_of("bad.xml", "<score-partwise><part><measure><attributes><divisions>0</divisions>"
                            "</attributes></measure></part></score-partwise>") ==
        "bad.xml:1:44: bad divisions '0'");
  CHECK(error_of("x.xml", "<opus/>") == "x.xml:1:1: not a MusicXML score (root element <opus>)");
}

std::string pitch_note(const std::string& pitch, const std::string& extra = "") {
  return "<note><pitch>" + pitch + "</pitch><duration>2</duration>" + extra + "</note>";
}
std::string one_part(const std::string& measures) {
  return "<score-partwise><part id=\"P1\">" + measures + "</part></score-partwise>";
}

TEST_CASE("musicxml: a part without a TAB staff gives its sounding pitches, not on a string") {
  // Pitches, the tie and the tunings of the oracle fixture (alphaTab checks the times).
  const Score f = io::read_score(FRETHAND_FIXTURE_DIR "/io/oracle/pitches.musicxml");
  REQUIRE(f.track_tunings.size() == 3);
  CHECK(f.track_tunings[0] == std::vector<int>{64, 59, 55, 50, 45, 40}); // to place them on
  CHECK(f.track_tunings[2].empty());                                     // drums: none read
  std::vector<int> guitar;
  for (const Note& n : f.notes) {
    CHECK(n.string == 0);
    CHECK(n.fret == 0);
    if (n.track == 0) guitar.push_back(n.pitch);
  }
  // E3 F#4 Bb4 C4 E4 G4 A4 A4 D#5 written, an octave lower sounding; the 8vb clef changes none.
  CHECK(guitar == std::vector<int>{40, 54, 58, 48, 52, 55, 57, 57, 63});

  // A tie on a transposed staff is one note (alphaTab 1.8.4 loses it: reader_differences.md).
  const std::string transposed =
      "<attributes><divisions>2</divisions><transpose><chromatic>0</chromatic>"
      "<octave-change>-1</octave-change></transpose></attributes>";
  const Score tied = read_text(
      "tie.xml",
      one_part("<measure>" + transposed +
               pitch_note("<step>A</step><octave>4</octave>", "<tie type=\"start\"/>") +
               pitch_note("<step>A</step><octave>4</octave>", "<tie type=\"stop\"/>") +
               pitch_note("<step>B</step><alter>-0.5</alter><octave>4</octave>") + "</measure>"));
  REQUIRE(tied.notes.size() == 2);
  CHECK(tied.notes[0].pitch == 57);
  CHECK(tied.notes[0].duration == doctest::Approx(1.0)); // two quarters at 120 BPM
  CHECK(has(tied.notes[0].techniques, Technique::tie_origin));
  CHECK(tied.notes[1].pitch == 59); // a quarter-tone flat is cut to B, as alphaTab does

  // A TAB staff whose tuning comes in the second measure: the part's notes are its tab's.
  const std::string late_tab =
      one_part("<measure><attributes><divisions>2</divisions></attributes>" +
               pitch_note("<step>E</step><octave>4</octave>") + "</measure><measure>" + kTab +
               tab_note(1, 5) + "</measure>");
  const Score tab = read_text("late.xml", late_tab);
  REQUIRE(tab.notes.size() == 1);
  CHECK(tab.notes[0].string == 1);
  CHECK(tab.notes[0].pitch == 48); // G2 + 5 on the 4-string tuning

  CHECK(error_of("p.xml", one_part("<measure>" + pitch_note("<step>H</step><octave>4</octave>") +
                                   "</measure>")) == "p.xml:1:46: bad <step> 'H' (expected A..G)");
  CHECK(error_of("p.xml", one_part("<measure>" + pitch_note("<step>C</step>") + "</measure>")) ==
        "p.xml:1:46: <pitch> without <octave>");
  CHECK(
      error_of("p.xml", one_part("<measure><attributes><transpose><chromatic>12</chromatic>"
                                 "</transpose></attributes>" +
                                 pitch_note("<step>B</step><octave>9</octave>") + "</measure>")) ==
      "p.xml:1:119: pitch 143 is outside MIDI 0..127");
}

// <measure-repeat type="start">N</measure-repeat> in a measure's attributes (alphaTab's reading is
// checked by tests/fixtures/io/played/simile*.musicxml; these are the cases where we read the
// schema instead, and the errors).
std::string measure_repeat(const std::string& repeat) {
  return "<attributes><measure-style>" + repeat + "</measure-style></attributes>";
}
std::string quarter_notes(int string, int first_fret) {
  std::string notes;
  for (int i = 0; i < 4; ++i) notes += tab_note(string, first_fret + i);
  return notes;
}

TEST_CASE("musicxml: a measure-repeat bar sounds the bars it repeats, counted by its text") {
  const std::string start_one = measure_repeat("<measure-repeat type=\"start\">1</measure-repeat>");
  // Text 2 without slashes: two bars (alphaTab reads slashes only, default 1: one bar).
  const std::string start_two = measure_repeat("<measure-repeat type=\"start\">2</measure-repeat>");
  const std::string stop = measure_repeat("<measure-repeat type=\"stop\"/>");
  const std::string start_four =
      measure_repeat("<measure-repeat type=\"start\">4</measure-repeat>");
  const std::vector<std::string> measures = {kTab + quarter_notes(4, 0),
                                             start_one + quarter_notes(1, 9),
                                             stop + quarter_notes(3, 0),
                                             start_two + quarter_notes(1, 8),
                                             quarter_notes(1, 7),
                                             stop + quarter_notes(2, 0),
                                             start_four + quarter_notes(2, 4)};
  std::string xml = "<score-partwise><part id=\"P1\">";
  for (const std::string& m : measures) xml += "<measure>" + m + "</measure>";
  xml += "</part></score-partwise>";
  const Score s = read_text("simile.musicxml", xml);
  // What each bar sounds: (string, first fret) of its four quarters.
  const std::vector<std::pair<int, int>> sounded = {{4, 0}, {4, 0}, {3, 0}, {4, 0},
                                                    {3, 0}, {2, 0}, {2, 4}};
  REQUIRE(s.notes.size() == 4 * sounded.size());
  for (std::size_t bar = 0; bar < sounded.size(); ++bar) {
    CAPTURE(bar);
    for (std::size_t beat = 0; beat < 4; ++beat) {
      const Note& n = s.notes[4 * bar + beat];
      CHECK(n.bar == static_cast<int>(bar));
      CHECK(n.string == sounded[bar].first);
      CHECK(n.fret == sounded[bar].second + static_cast<int>(beat));
      CHECK(n.onset ==
            doctest::Approx(2.0 * static_cast<double>(bar) + 0.5 * static_cast<double>(beat)));
      CHECK(n.duration == doctest::Approx(0.5));
    }
  }
}

TEST_CASE("musicxml: a malformed measure-repeat is an error at its place") {
  const auto error_in_measure = [](const std::string& style) {
    return error_of("bad.xml", "<score-partwise><part id=\"P1\"><measure>" + kTab +
                                   "<attributes>\n" + style + "</attributes>" + tab_note(1, 0) +
                                   "</measure></part></score-partwise>");
  };
  CHECK(error_in_measure("<measure-style><measure-repeat type=\"begin\">1</measure-repeat>"
                         "</measure-style>") ==
        "bad.xml:2:16: bad <measure-repeat type=\"begin\"> (start or stop)");
  CHECK(error_in_measure("<measure-style><measure-repeat/></measure-style>") ==
        "bad.xml:2:16: bad <measure-repeat type=\"\"> (start or stop)");
  CHECK(error_in_measure("<measure-style><measure-repeat type=\"start\" slashes=\"x\"/>"
                         "</measure-style>") ==
        "bad.xml:2:16: bad <measure-repeat slashes=\"x\"> (expected a positive integer)");
  CHECK(error_in_measure("<measure-style><measure-repeat type=\"start\">two</measure-repeat>"
                         "</measure-style>") ==
        "bad.xml:2:16: bad <measure-repeat> 'two' (expected the number of bars repeated, 1 or "
        "more)");
  CHECK(error_in_measure("<measure-style number=\"0\"><measure-repeat type=\"stop\"/>"
                         "</measure-style>") ==
        "bad.xml:2:1: bad <measure-style number=\"0\"> (expected a staff, 1..64)");
}

TEST_CASE("mxl: the same score zipped, and a zip that is neither .mxl nor .gp") {
  // Built with Python's zipfile (tests/fixtures/io/make_zip_fixtures.py): not MusicXML inside.
  CHECK_THROWS_WITH_AS(
      io::read_score(FRETHAND_FIXTURE_DIR "/io/python_made.zip", io::ReadOptions{}),
      doctest::Contains("no score.gpif"), io::ParseError);
  const Score s = io::read_score(FRETHAND_FIXTURE_DIR "/io/oracle/features.mxl");
  CHECK(s.notes.size() ==
        io::read_score(FRETHAND_FIXTURE_DIR "/io/oracle/features.musicxml").notes.size());
}

TEST_CASE("alphatex: fingers, chords, tuning and tempo in a few beats") {
  const Score s = read_text("a.atex", "\\tempo 90 \\tuning (D4 A3 F3 D3) \n"
                                      ":8 (2.1{lf 2} 3.2{lf 5}) 0.4{lf 1}.4 r 5.3{x}");
  CHECK(s.tuning == std::vector<int>{62, 57, 53, 50});
  CHECK(s.initial_bpm() == 90);
  REQUIRE(s.notes.size() == 4);
  CHECK(s.notes[0].string == 1);
  CHECK(s.notes[0].finger == 1); // lf 2 = index
  CHECK(s.notes[1].finger == 4); // lf 5 = little
  CHECK(s.notes[2].finger == 0); // lf 1 = thumb
  CHECK(s.notes[2].onset == doctest::Approx(60.0 / 90 / 2));
  CHECK(s.notes[2].duration == doctest::Approx(60.0 / 90));
  CHECK(s.notes[3].onset == doctest::Approx(60.0 / 90 * 2.5)); // after the quarter rest
  CHECK(has(s.notes[3].techniques, Technique::dead_note));
}

TEST_CASE("alphatex: errors carry the line and column") {
  CHECK(error_of("a.atex", "3.3 4.4\n 3.9") == "a.atex:2:2: string 9 but the staff has 6 strings");
  CHECK(error_of("a.atex", "3.3.5") == "a.atex:1:6: bad duration 5 (expected 1, 2, 4, ... 256)");
  CHECK(error_of("a.atex", "3.3{tu 4}") ==
        "a.atex:1:10: bad tuplet (expected 3, 5, 6, 7, 9, 10, 11, 12 or two numbers)");
  CHECK(error_of("a.atex", "\\title \"open") == "a.atex:1:8: unterminated string");
  CHECK(error_of("a.atex", "3.3*99999") == "a.atex:1:1: beat repeat count out of range");
  CHECK(error_of("a.atex", "3.3 @") == "a.atex:1:5: unexpected '@'");
}

TEST_CASE(
    "a capo: frets written from it, pitches sounding above it (GP5, GPIF, MusicXML, alphaTex)") {
  // The capo fixtures (alphaTab reads the same pitches: tests/alphatab) with their capo fret and
  // the pitch of their first note, the lowest string's first fret written.
  const struct {
    const char* file;
    int capo, first_pitch;
  } cases[] = {{"/io/played/capo.gp5", 3, 43},
               {"/io/oracle/capo.musicxml", 2, 42},
               {"/io/oracle/capo.atex", 3, 43}};
  for (const auto& c : cases) {
    INFO(c.file);
    const Score s = io::read_score(std::string(FRETHAND_FIXTURE_DIR) + c.file);
    REQUIRE(s.track_capos.size() == 1);
    CHECK(s.track_capos[0] == c.capo);
    REQUIRE(!s.notes.empty());
    CHECK(s.notes.front().pitch == c.first_pitch);
    for (const Note& n : s.notes)
      CHECK(n.pitch == s.tuning[static_cast<std::size_t>(n.string - 1)] + c.capo + n.fret);
    // The hand presses from the nut: a written fret f has its fingertip goal in the fretboard's
    // zone of fret capo + f (capo 2, fret 3: fret 5), an open string under the capo has none.
    Score pressed = s;
    frets_from_nut(pressed);
    const GoalTrack goals(pressed, 60);
    const Fretboard board;
    std::size_t open = 0, fretted = 0;
    for (std::size_t i = 0; i < s.notes.size(); ++i) {
      const Note& n = s.notes[i];
      CAPTURE(i);
      CHECK(pressed.notes[i].pitch == n.pitch);
      const int goal = goals.at(first_frame_at(n.onset + n.duration / 2, 60))
                           .fret[static_cast<std::size_t>(n.string - 1)];
      if (n.fret == 0) {
        CHECK(goal == 0);
        ++open;
      } else {
        CHECK(board.fret_zone(board.goal_point(n.string, goal).z) == c.capo + n.fret);
        ++fretted;
      }
    }
    CHECK(open > 0);
    CHECK(fretted > 0);
  }
}
