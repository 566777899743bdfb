// Notes JSON reader: the JSON `frethand notes --json` writes (notes_json.hpp) read back exactly,
// its detection next to JAMS, and malformed files (columns counted by hand, 1-based).
#include <doctest/doctest.h>

#include <frethand/io/notes_json.hpp>
#include <frethand/io/reader.hpp>

#include <string>
#include <vector>

using namespace frethand;

namespace {
std::vector<std::uint8_t> bytes_of(const std::string& text) { return {text.begin(), text.end()}; }
std::string error_of(const std::string& text, const std::string& name = "t.notes.json") {
  try {
    io::read_score_from_bytes(name, bytes_of(text));
  } catch (const io::ParseError& e) {
    return e.what();
  }
  return "";
}
// One note between the members every file needs.
std::string with_note(const std::string& note) {
  return "{\"tuning\":[64,59,55,50,45,40],\"track_tunings\":[[64,59,55,50,45,40]],"
         "\"tempo_bpm\":120,\"played_bars\":[],\"notes\":[" +
         note + "]}";
}
} // namespace

TEST_CASE("notes json: every member read back, and written again byte for byte") {
  const std::string path = FRETHAND_FIXTURE_DIR "/io/notes_json/two_tracks.notes.json";
  const Score s = io::read_score(path);
  CHECK(s.tuning == std::vector<int>{64, 59, 55, 50, 45, 40});
  REQUIRE(s.track_tunings.size() == 2);
  CHECK(s.track_tunings[1] == std::vector<int>{43, 38, 33, 28});
  CHECK(s.track_names.size() == 2);
  CHECK(s.initial_bpm() == 96.5);
  REQUIRE(s.played_bars.size() == 4);
  CHECK(s.played_bars[2].bar == 0);
  CHECK(s.played_bars[3].bar == 1);
  REQUIRE(s.notes.size() == 3);
  const Note& a = s.notes[1];
  CHECK(a.string == 6);
  CHECK(a.fret == 3);
  CHECK(a.onset == 0.123456789); // not quantised to a grid
  CHECK(a.duration == 0.25);
  CHECK(a.finger == 2);
  CHECK(a.track == 0);
  CHECK(a.bar == 0);
  CHECK(a.techniques == (Technique::hammer_on | Technique::tie_origin));
  CHECK(s.notes[0].track == 1); // string 4 of the 4-string second track
  CHECK_FALSE(s.notes[0].finger.has_value());
  CHECK(s.notes[0].duration == 1e-3);
  CHECK(s.notes[2].finger == 0);
  CHECK(s.notes[2].techniques == (Technique::harmonic | Technique::let_ring | Technique::grace));

  // The writer's own output reads back into the same JSON; --track picks a track's tuning.
  const std::string json = io::notes_json(s);
  CHECK(io::notes_json(io::read_score_from_bytes("again.json", bytes_of(json))) == json);
  io::ReadOptions bass;
  bass.track = 1;
  const Score b = io::read_score(path, bass);
  CHECK(b.tuning == std::vector<int>{43, 38, 33, 28});
  CHECK(b.notes.size() == 1);
}

TEST_CASE("notes json: detected by its name or by its members, apart from JAMS") {
  const auto detect = [](const std::string& name, const std::string& text) {
    return io::detect_format(name, bytes_of(text));
  };
  const std::string notes = with_note("");
  CHECK(detect("a.notes.json", notes) == io::Format::notes_json);
  CHECK(detect("a.NOTES.JSON", "not json") == io::Format::notes_json);
  CHECK(detect("a.json", notes) == io::Format::notes_json);
  CHECK(detect("stdin", " \n" + notes) == io::Format::notes_json);
  CHECK(detect("a.json", "{\"annotations\":[],\"tuning\":[],\"notes\":[]}") == io::Format::jams);
  CHECK(detect("a.json", "{\"annotations\":[]}") == io::Format::jams);
  CHECK(detect("a.jams", notes) == io::Format::jams);
  CHECK(detect("a.json", "{\"tuning\":[") == io::Format::jams); // unparsed: JAMS says why
  CHECK(std::string(io::format_name(io::Format::notes_json)) == "notes_json");
}

TEST_CASE("notes json: malformed files name the place and the problem") {
  // "t.notes.json:1:COL: message" with COL the 1-based column of the first `at` in `text`.
  const auto expect = [](const std::string& text, const std::string& at, const std::string& msg) {
    const std::size_t column = text.find(at) + 1;
    CHECK(error_of(text) == "t.notes.json:1:" + std::to_string(column) + ": " + msg);
  };
  CHECK(error_of("[]") == "t.notes.json:1:1: a notes JSON file is a JSON object");
  CHECK(error_of("{\"tuning\":[64]") == "t.notes.json:1:15: unexpected end of JSON");
  expect("{\"tuning\":[64,59]}", "{", "missing \"track_tunings\"");
  expect("{\"tuning\":[],\"track_tunings\":[]}", "[", "\"tuning\" must have 1 .. 32 strings");
  expect("{\"tuning\":[64,128]}", "128", "a MIDI pitch must be a whole number (0 .. 127)");
  expect("{\"tuning\":\"EADGBE\"}", "\"EADGBE", "\"tuning\" must be an array");
  expect("{\"tuning\":[64],\"track_tunings\":[],\"tempo_bpm\":0}", "0}",
         "\"tempo_bpm\" must be a number (1 .. 2000)");
  expect("{\"tuning\":[64],\"track_tunings\":[],\"tempo_bpm\":1,\"played_bars\":[-1]}", "-1",
         "a played bar must be a whole number (0 .. 1e+07)");

  // Each note problem, at the note or at its member.
  const std::string note = "{\"string\":1,\"fret\":0,\"onset\":0,\"duration\":1,\"finger\":null,"
                           "\"track\":0,\"bar\":-1,\"techniques\":[]}";
  CHECK(error_of(with_note(note)).empty());
  // The note with `from` replaced by `to`; the error is at the first `at`.
  const auto bad_note = [&](const std::string& from, const std::string& to, const std::string& at,
                            const std::string& msg) {
    std::string n = note;
    n.replace(n.find(from), from.size(), to);
    expect(with_note(n), at, msg);
  };
  expect(with_note("1"), "1]", "a note must be an object");
  bad_note("\"fret\":0,", "", "{\"string", "missing \"fret\"");
  bad_note("\"finger\":null,", "", "{\"string", "missing \"finger\"");
  bad_note("\"string\":1", "\"string\":\"1\"", "\"1\"", "\"string\" must be a number");
  bad_note("\"string\":1", "\"string\":7", "7",
           "string 7 is out of range for the 6-string tuning of track 0");
  bad_note("\"string\":1", "\"string\":1.5", "1.5", "\"string\" must be a whole number (1 .. 32)");
  bad_note("\"fret\":0", "\"fret\":100", "100", "\"fret\" must be a whole number (0 .. 99)");
  bad_note("\"duration\":1", "\"duration\":-0.5", "-0.5",
           "\"duration\" (seconds) must be a number (0 .. 1e+06)");
  bad_note("\"onset\":0", "\"onset\":1e999", "1e999", "number out of range");
  bad_note("\"finger\":null", "\"finger\":5", "5,\"track",
           "\"finger\" (or null) must be a whole number (0 .. 4)");
  bad_note("\"track\":0", "\"track\":1", "{\"string",
           "track 1 is not in \"track_tunings\" (1 tracks)");
  bad_note("\"bar\":-1", "\"bar\":-2", "-2", "\"bar\" must be a whole number (-1 .. 1e+07)");
  bad_note("[]}", "[\"tie\",\"sweep\"]}", "\"sweep", "unknown technique \"sweep\"");
  bad_note("[]}", "[7]}", "7]", "a technique must be a name in quotes");
  bad_note("\"fret\":0", "\"fret\":2,\"pitch\":60", "60",
           "pitch 60 is not string 1 fret 2 (66) on track 0's tuning");
  bad_note("\"string\":1,", "", "{\"fret", "missing \"string\" (or a \"pitch\")");
  bad_note("\"string\":1", "\"string\":0", "0,\"fret",
           "\"string\" must be a whole number (1 .. 32)");
  bad_note("\"string\":1,\"fret\":0", "\"string\":0,\"fret\":3,\"pitch\":50", "3,",
           "\"fret\" must be a whole number (0 .. 0)");
  bad_note("\"string\":1", "\"pitch\":128", "128",
           "\"pitch\" (MIDI, or -1: unknown) must be a whole number (-1 .. 127)");
}

TEST_CASE("notes json: the pitch of every note, and pitch-only notes without a string") {
  const std::string tabbed = "{\"string\":2,\"fret\":1,\"onset\":0,\"duration\":1,"
                             "\"finger\":null,\"track\":0,\"bar\":-1,\"techniques\":[]}";
  const std::string pitch_only = "{\"pitch\":47,\"onset\":0.5,\"duration\":1,"
                                 "\"finger\":null,\"track\":0,\"bar\":-1,\"techniques\":[]}";
  const Score s =
      io::read_score_from_bytes("t.notes.json", bytes_of(with_note(tabbed + "," + pitch_only)));
  REQUIRE(s.notes.size() == 2);
  CHECK(s.notes[0].pitch == 60); // B string (59), fret 1: from the tuning
  CHECK(s.notes[0].has_tab());
  CHECK(s.notes[1].pitch == 47);
  CHECK(s.notes[1].string == 0);
  CHECK(s.notes[1].fret == 0);
  CHECK_FALSE(s.notes[1].has_tab());
  CHECK_FALSE(s.notes[1].is_fretting_goal());
  CHECK(s.notes_without_tab() == 1);
  const std::string json = io::notes_json(s);
  CHECK(json.find("{\"string\":0,\"fret\":0,\"pitch\":47,") != std::string::npos);
  CHECK(json.find("{\"string\":2,\"fret\":1,\"pitch\":60,") != std::string::npos);
  CHECK(io::notes_json(io::read_score_from_bytes("again.json", bytes_of(json))) == json);
}
