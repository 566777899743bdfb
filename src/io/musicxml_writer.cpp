// MusicXML TAB writer; see include/frethand/io/musicxml_writer.hpp.
#include <frethand/io/musicxml_writer.hpp>

#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>
#include <vector>

namespace frethand::io {
namespace {

constexpr int kDivisions = 4;            // per quarter: a 16th is one division
constexpr int kMeasure = 4 * kDivisions; // 4/4
constexpr const char kLetters[] = "CDEFGAB";
constexpr int kNatural[7] = {0, 2, 4, 5, 7, 9, 11};

struct Spelling {
  char step;
  int alter;
  int octave;
};

// Spells a MIDI pitch in the key with `fifths`: the key's scale degrees as the key signature
// writes them (Cb in Gb major, E# in F# major), other pitches with sharps in sharp keys and
// flats in flat keys.
Spelling spell(int midi, int fifths) {
  const int pc = ((midi % 12) + 12) % 12;
  const int tonic_pc = ((7 * fifths) % 12 + 12) % 12;
  const int tonic_letter = ((4 * fifths) % 7 + 7) % 7;
  constexpr int kMajor[7] = {0, 2, 4, 5, 7, 9, 11};
  int letter = -1;
  for (int degree = 0; degree < 7 && letter < 0; ++degree)
    if ((tonic_pc + kMajor[degree]) % 12 == pc) letter = (tonic_letter + degree) % 7;
  for (int l = 0; l < 7 && letter < 0; ++l) // naturals outside the key stay natural
    if (kNatural[l] == pc) letter = l;
  if (letter < 0) { // chromatic: the natural below (sharp keys) or above (flat keys)
    for (int l = 0; l < 7; ++l) {
      const int up = (pc - kNatural[l] + 12) % 12;
      if ((fifths >= 0 && up == 1) || (fifths < 0 && up == 11)) letter = l;
    }
  }
  int alter = pc - kNatural[letter];
  if (alter > 6) alter -= 12;
  if (alter < -6) alter += 12;
  // The octave belongs to the letter: Cb4 sounds as B3, B#3 as C4.
  const int octave = (midi - alter) / 12 - 1;
  return Spelling{kLetters[letter], alter, octave};
}

// Note value of a duration in 16ths: type name and dot, or nullptr when none fits.
const char* note_type(int sixteenths, bool& dotted) {
  static const std::map<int, const char*> plain = {
      {1, "16th"}, {2, "eighth"}, {4, "quarter"}, {8, "half"}, {16, "whole"}};
  dotted = false;
  if (auto it = plain.find(sixteenths); it != plain.end()) return it->second;
  if (sixteenths % 3 == 0)
    if (auto it = plain.find(sixteenths / 3 * 2); it != plain.end()) {
      dotted = true;
      return it->second;
    }
  return nullptr;
}

int to_sixteenths(double seconds, double bpm, const char* what) {
  const double q = seconds * bpm / 60.0 * kDivisions;
  const double r = std::round(q);
  if (std::abs(q - r) > 1e-6 || r < 0 || r > 1e7)
    throw std::invalid_argument(std::string("write_musicxml_tab: ") + what +
                                " is not a whole number of 16ths");
  return static_cast<int>(r);
}

struct Writer {
  std::string out;
  int fifths = 0;
  void line(int indent, const std::string& text) {
    out.append(static_cast<std::size_t>(indent) * 2, ' ');
    out += text;
    out += '\n';
  }
  std::string pitch_xml(int midi) const {
    const Spelling s = spell(midi, fifths);
    std::string x = "<pitch><step>" + std::string(1, s.step) + "</step>";
    if (s.alter) x += "<alter>" + std::to_string(s.alter) + "</alter>";
    return x + "<octave>" + std::to_string(s.octave) + "</octave></pitch>";
  }
  void note(const std::string& body, int length, bool chord) {
    bool dotted = false;
    const char* type = note_type(length, dotted);
    if (!type)
      throw std::invalid_argument("write_musicxml_tab: a duration of " + std::to_string(length) +
                                  " 16ths is not one note value");
    line(3, "<note>");
    if (chord) line(4, "<chord/>");
    line(4, body);
    line(4, "<duration>" + std::to_string(length) + "</duration>");
    line(4, "<voice>1</voice>");
    line(4, std::string("<type>") + type + "</type>");
    if (dotted) line(4, "<dot/>");
  }
  void end_note() { line(3, "</note>"); }
  // Rests filling `length` 16ths, largest values first.
  void rests(int length) {
    while (length > 0) {
      int take = length;
      bool dotted = false;
      while (!note_type(take, dotted)) --take;
      note("<rest/>", take, false);
      end_note();
      length -= take;
    }
  }
};

} // namespace

std::string write_musicxml_tab(const Score& score, const MusicXmlWriteOptions& options) {
  if (score.tuning.empty() || score.tuning.size() > 16)
    throw std::invalid_argument("write_musicxml_tab: the score needs 1..16 strings");
  if (options.key_fifths < -7 || options.key_fifths > 7)
    throw std::invalid_argument("write_musicxml_tab: key_fifths must be in -7..7");
  const double bpm = score.initial_bpm();
  if (!(bpm > 0 && bpm < 1000)) throw std::invalid_argument("write_musicxml_tab: bad tempo");
  for (const TempoChange& t : score.tempo_map)
    if (t.bpm != bpm) throw std::invalid_argument("write_musicxml_tab: one tempo only");

  // Events: notes grouped by onset, in 16ths.
  struct Event {
    int start = 0, length = 0;
    std::vector<const Note*> notes;
  };
  std::vector<Event> events;
  for (const Note& n : score.notes) {
    if (n.string < 1 || n.string > score.string_count() || n.fret < 0 || n.fret > 99)
      throw std::invalid_argument("write_musicxml_tab: a note's string or fret is out of range");
    const int start = to_sixteenths(n.onset, bpm, "an onset");
    const int length = to_sixteenths(n.duration, bpm, "a duration");
    if (length <= 0) throw std::invalid_argument("write_musicxml_tab: a zero-length note");
    if (!events.empty() && events.back().start == start) {
      if (events.back().length != length)
        throw std::invalid_argument("write_musicxml_tab: chord notes of different lengths");
      events.back().notes.push_back(&n);
      continue;
    }
    if (!events.empty() && start < events.back().start + events.back().length)
      throw std::invalid_argument("write_musicxml_tab: overlapping notes (one voice only)");
    events.push_back(Event{start, length, {&n}});
  }

  Writer w;
  w.fifths = options.key_fifths;
  w.line(0, "<?xml version=\"1.0\" encoding=\"UTF-8\" standalone=\"no\"?>");
  w.line(0, "<!DOCTYPE score-partwise PUBLIC \"-//Recordare//DTD MusicXML 4.0 Partwise//EN\" "
            "\"http://www.musicxml.org/dtds/partwise.dtd\">");
  w.line(0, "<score-partwise version=\"4.0\">");
  std::string title;
  for (char c : options.title) {
    if (c == '&')
      title += "&amp;";
    else if (c == '<')
      title += "&lt;";
    else if (c == '>')
      title += "&gt;";
    else
      title += c;
  }
  w.line(1, "<work><work-title>" + title + "</work-title></work>");
  w.line(1, "<identification><encoding><software>frethand</software></encoding></identification>");
  w.line(1,
         "<part-list><score-part id=\"P1\"><part-name>Guitar</part-name></score-part></part-list>");
  w.line(1, "<part id=\"P1\">");
  int measure = 0, cursor = 0; // cursor: 16ths written so far
  const auto open_measure = [&]() {
    ++measure;
    w.line(2, "<measure number=\"" + std::to_string(measure) + "\">");
    if (measure > 1) return;
    w.line(3, "<attributes>");
    w.line(4, "<divisions>" + std::to_string(kDivisions) + "</divisions>");
    w.line(4, "<key><fifths>" + std::to_string(options.key_fifths) + "</fifths></key>");
    w.line(4, "<time><beats>4</beats><beat-type>4</beat-type></time>");
    w.line(4, "<clef><sign>TAB</sign><line>5</line></clef>");
    w.line(4, "<staff-details>");
    w.line(5, "<staff-lines>" + std::to_string(score.string_count()) + "</staff-lines>");
    // Staff line 1 is the bottom line: the lowest string.
    for (int line = 1; line <= score.string_count(); ++line) {
      const Spelling s =
          spell(score.tuning[static_cast<std::size_t>(score.string_count() - line)], 0);
      std::string t = "<staff-tuning line=\"" + std::to_string(line) + "\"><tuning-step>" +
                      std::string(1, s.step) + "</tuning-step>";
      if (s.alter) t += "<tuning-alter>" + std::to_string(s.alter) + "</tuning-alter>";
      w.line(5,
             t + "<tuning-octave>" + std::to_string(s.octave) + "</tuning-octave></staff-tuning>");
    }
    w.line(4, "</staff-details>");
    w.line(3, "</attributes>");
    char tempo[32];
    std::snprintf(tempo, sizeof tempo, "%.6g", bpm);
    w.line(3, std::string("<direction placement=\"above\"><direction-type><metronome>"
                          "<beat-unit>quarter</beat-unit><per-minute>") +
                  tempo + "</per-minute></metronome></direction-type><sound tempo=\"" + tempo +
                  "\"/></direction>");
  };
  const auto fill_to = [&](int target) { // rests up to `target`, across barlines
    while (cursor < target) {
      if (cursor % kMeasure == 0) {
        if (cursor > 0) w.line(2, "</measure>");
        open_measure();
      }
      const int room = std::min(target - cursor, kMeasure - cursor % kMeasure);
      w.rests(room);
      cursor += room;
    }
  };
  for (const Event& e : events) {
    fill_to(e.start);
    if (cursor % kMeasure == 0) {
      if (cursor > 0) w.line(2, "</measure>");
      open_measure();
    }
    if (cursor % kMeasure + e.length > kMeasure)
      throw std::invalid_argument("write_musicxml_tab: a note crosses a barline");
    for (std::size_t i = 0; i < e.notes.size(); ++i) {
      const Note& n = *e.notes[i];
      w.note(w.pitch_xml(score.tuning[static_cast<std::size_t>(n.string - 1)] + n.fret), e.length,
             i > 0);
      std::string tech = "<notations><technical>";
      if (n.finger && *n.finger >= 1 && *n.finger <= 4)
        tech += "<fingering>" + std::to_string(*n.finger) + "</fingering>";
      tech += "<string>" + std::to_string(n.string) + "</string><fret>" + std::to_string(n.fret) +
              "</fret></technical></notations>";
      w.line(4, tech);
      w.end_note();
    }
    cursor += e.length;
  }
  if (measure == 0) open_measure();
  fill_to((cursor + kMeasure - 1) / kMeasure * kMeasure); // complete the last measure
  w.line(2, "</measure>");
  w.line(1, "</part>");
  w.line(0, "</score-partwise>");
  return w.out;
}

} // namespace frethand::io
