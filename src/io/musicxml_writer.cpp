// MusicXML TAB writer; see include/frethand/io/tab_writer.hpp.
#include "tab_layout.hpp"

#include <frethand/io/tab_writer.hpp>

#include <cstdio>
#include <numeric>
#include <stdexcept>
#include <vector>

namespace frethand::io {
namespace {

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

struct Writer {
  std::string out;
  int fifths = 0;
  long unit = 1; // layout ticks per division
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
  std::string divisions(long ticks) const { return std::to_string(ticks / unit); }
  // One <note> (a rest when `note` is null) of one written value.
  void note(const layout::LaidBeat& beat, const layout::LaidNote* note, int voice, bool chord,
            const layout::LaidTrack& track) {
    const layout::Value& v = beat.value;
    line(3, "<note>");
    if (chord) line(4, "<chord/>");
    if (note) {
      const Note& n = *note->note;
      line(4,
           pitch_xml(track.tuning[static_cast<std::size_t>(n.string - 1)] + track.capo + n.fret));
    } else {
      line(4, "<rest/>");
    }
    line(4, "<duration>" + divisions(v.ticks) + "</duration>");
    if (note && note->tie_in) line(4, "<tie type=\"stop\"/>");
    if (note && note->tie_out) line(4, "<tie type=\"start\"/>");
    line(4, "<voice>" + std::to_string(voice + 1) + "</voice>");
    line(4, std::string("<type>") + layout::type_name(v.type) + "</type>");
    for (int d = 0; d < v.dots; ++d) line(4, "<dot/>");
    if (v.tuplet)
      line(4, "<time-modification><actual-notes>" + std::to_string(v.tuplet) +
                  "</actual-notes><normal-notes>" + std::to_string(v.tuplet_normal) +
                  "</normal-notes></time-modification>");
    if (note) {
      const Note& n = *note->note;
      const bool first = !note->tie_in; // marks stand where the note starts
      if (has(n.techniques, Technique::dead_note)) line(4, "<notehead>x</notehead>");
      std::string x = "<notations>";
      if (note->tie_in) x += "<tied type=\"stop\"/>";
      if (note->tie_out) x += "<tied type=\"start\"/>";
      x += "<technical>";
      if (first && n.finger && *n.finger >= 1 && *n.finger <= 4)
        x += "<fingering>" + std::to_string(*n.finger) + "</fingering>";
      if (first && has(n.techniques, Technique::hammer_on))
        x += "<hammer-on type=\"start\">H</hammer-on>";
      if (first && has(n.techniques, Technique::pull_off))
        x += "<pull-off type=\"start\">P</pull-off>";
      x += "<string>" + std::to_string(n.string) + "</string><fret>" + std::to_string(n.fret) +
           "</fret>";
      if (first && has(n.techniques, Technique::harmonic)) x += "<harmonic><natural/></harmonic>";
      x += "</technical>";
      if (first && has(n.techniques, Technique::vibrato))
        x += "<ornaments><wavy-line type=\"start\"/></ornaments>";
      if (first && has(n.techniques, Technique::slide_legato))
        x += "<slide type=\"start\"/>";
      else if (first && has(n.techniques, Technique::slide_shift))
        x += "<glissando type=\"start\"/>";
      line(4, x + "</notations>");
    }
    line(3, "</note>");
  }
  void tempo(double bpm) {
    char text[32];
    std::snprintf(text, sizeof text, "%.6g", bpm);
    line(3, std::string("<direction placement=\"above\"><direction-type><metronome>"
                        "<beat-unit>quarter</beat-unit><per-minute>") +
                text + "</per-minute></metronome></direction-type><sound tempo=\"" + text +
                "\"/></direction>");
  }
};

std::string escaped(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '&')
      out += "&amp;";
    else if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '"')
      out += "&quot;";
    else
      out += c;
  }
  return out;
}

} // namespace

std::string write_musicxml_tab(const Score& score, const TabWriteOptions& options,
                               TabWriteWarnings* warnings) {
  if (score.tuning.empty() || score.tuning.size() > 16)
    throw std::invalid_argument("write_musicxml_tab: the score needs 1..16 strings");
  if (options.key_fifths < -7 || options.key_fifths > 7)
    throw std::invalid_argument("write_musicxml_tab: key_fifths must be in -7..7");
  layout::Layout laid;
  try {
    laid = layout::lay_out(score);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("write_musicxml_tab: ") + e.what());
  }
  if (!(laid.bpm > 0 && laid.bpm < 1000))
    throw std::invalid_argument("write_musicxml_tab: bad tempo");
  if (warnings && laid.moved)
    warnings->push_back(std::to_string(laid.moved) +
                        " onsets or ends moved to the nearest note value that can be written");

  // Divisions: as coarse as every written length allows, at least sixteenths.
  Writer w;
  w.fifths = options.key_fifths;
  long g = layout::kTicksPerQuarter / 4;
  for (const layout::LaidTrack& t : laid.tracks)
    for (const layout::LaidBar& b : t.bars) {
      g = std::gcd(g, b.length);
      for (const auto& voice : b.voices)
        for (const layout::LaidBeat& beat : voice) g = std::gcd(g, beat.value.ticks);
    }
  w.unit = g;

  w.line(0, "<?xml version=\"1.0\" encoding=\"UTF-8\" standalone=\"no\"?>");
  w.line(0, "<!DOCTYPE score-partwise PUBLIC \"-//Recordare//DTD MusicXML 4.0 Partwise//EN\" "
            "\"http://www.musicxml.org/dtds/partwise.dtd\">");
  w.line(0, "<score-partwise version=\"4.0\">");
  w.line(1, "<work><work-title>" + escaped(options.title) + "</work-title></work>");
  w.line(1, "<identification><encoding><software>frethand</software></encoding></identification>");
  std::string parts = "<part-list>";
  for (std::size_t p = 0; p < laid.tracks.size(); ++p)
    parts += "<score-part id=\"P" + std::to_string(p + 1) + "\"><part-name>" +
             escaped(laid.tracks[p].name.empty() ? "Guitar" : laid.tracks[p].name) +
             "</part-name></score-part>";
  w.line(1, parts + "</part-list>");
  for (std::size_t p = 0; p < laid.tracks.size(); ++p) {
    const layout::LaidTrack& track = laid.tracks[p];
    const int strings = static_cast<int>(track.tuning.size());
    w.line(1, "<part id=\"P" + std::to_string(p + 1) + "\">");
    for (std::size_t m = 0; m < track.bars.size(); ++m) {
      const layout::LaidBar& bar = track.bars[m];
      const std::string time = "<time><beats>" + std::to_string(bar.beats) + "</beats><beat-type>" +
                               std::to_string(bar.beat_type) + "</beat-type></time>";
      w.line(2, "<measure number=\"" + std::to_string(m + 1) + "\">");
      if (m == 0) {
        w.line(3, "<attributes>");
        w.line(4, "<divisions>" + w.divisions(layout::kTicksPerQuarter) + "</divisions>");
        w.line(4, "<key><fifths>" + std::to_string(options.key_fifths) + "</fifths></key>");
        w.line(4, time);
        w.line(4, "<clef><sign>TAB</sign><line>5</line></clef>");
        w.line(4, "<staff-details>");
        w.line(5, "<staff-lines>" + std::to_string(strings) + "</staff-lines>");
        // Staff line 1 is the bottom line: the lowest string.
        for (int line = 1; line <= strings; ++line) {
          const Spelling s = spell(track.tuning[static_cast<std::size_t>(strings - line)], 0);
          std::string t = "<staff-tuning line=\"" + std::to_string(line) + "\"><tuning-step>" +
                          std::string(1, s.step) + "</tuning-step>";
          if (s.alter) t += "<tuning-alter>" + std::to_string(s.alter) + "</tuning-alter>";
          w.line(5, t + "<tuning-octave>" + std::to_string(s.octave) +
                        "</tuning-octave></staff-tuning>");
        }
        if (track.capo) w.line(5, "<capo>" + std::to_string(track.capo) + "</capo>");
        w.line(4, "</staff-details>");
        w.line(3, "</attributes>");
        if (p == 0) w.tempo(laid.bpm);
      } else if (bar.beats != track.bars[m - 1].beats ||
                 bar.beat_type != track.bars[m - 1].beat_type) {
        w.line(3, "<attributes>" + time + "</attributes>");
      }
      bool first_voice = true;
      for (std::size_t v = 0; v < bar.voices.size(); ++v) {
        if (bar.voices[v].empty()) continue;
        if (!first_voice)
          w.line(3, "<backup><duration>" + w.divisions(bar.length) + "</duration></backup>");
        first_voice = false;
        for (const layout::LaidBeat& beat : bar.voices[v]) {
          if (p == 0 && beat.tempo > 0) w.tempo(beat.tempo);
          if (beat.notes.empty()) w.note(beat, nullptr, static_cast<int>(v), false, track);
          for (std::size_t i = 0; i < beat.notes.size(); ++i)
            w.note(beat, &beat.notes[i], static_cast<int>(v), i > 0, track);
        }
      }
      w.line(2, "</measure>");
    }
    w.line(1, "</part>");
  }
  w.line(0, "</score-partwise>");
  return w.out;
}

} // namespace frethand::io
