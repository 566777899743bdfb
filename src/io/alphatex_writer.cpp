// alphaTex writer; see include/frethand/io/tab_writer.hpp. The layout is alphaTab's exporter's
// (the corpus' notation legend): \track, \staff {tabs}, \tuning, then per voice \voice and its
// bars, bar metadata (\ts) before a bar's beats, `fret.string{marks}.duration{beat marks}`.
#include "tab_layout.hpp"

#include <frethand/core/tuning.hpp>
#include <frethand/io/tab_writer.hpp>

#include <cstdio>
#include <stdexcept>

namespace frethand::io {
namespace {

std::string quoted(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", v);
  return text;
}

// A note of a beat: `fret.string` with its marks (a tie's continuation: {t}).
std::string note_text(const layout::LaidNote& laid) {
  const Note& n = *laid.note;
  std::string marks;
  const auto mark = [&](const std::string& m) { marks += (marks.empty() ? "" : " ") + m; };
  if (laid.tie_in) {
    mark("t");
  } else {
    if (n.finger && *n.finger >= 0 && *n.finger <= 4) mark("lf " + std::to_string(*n.finger + 1));
    if (has(n.techniques, Technique::hammer_on) || has(n.techniques, Technique::pull_off))
      mark("h");
    if (has(n.techniques, Technique::slide_legato)) mark("sl");
    if (has(n.techniques, Technique::slide_shift)) mark("ss");
    if (has(n.techniques, Technique::vibrato)) mark("v");
    if (has(n.techniques, Technique::harmonic)) mark("nh");
    if (has(n.techniques, Technique::let_ring)) mark("lr");
    if (has(n.techniques, Technique::palm_mute)) mark("pm");
  }
  if (has(n.techniques, Technique::dead_note) && !laid.tie_in) mark("x"); // keeps the fret
  const std::string text = std::to_string(n.fret) + "." + std::to_string(n.string);
  return marks.empty() ? text : text + "{" + marks + "}";
}

std::string beat_text(const layout::LaidBeat& beat) {
  std::string text;
  if (beat.notes.empty()) {
    text = "r";
  } else if (beat.notes.size() == 1) {
    text = note_text(beat.notes[0]);
  } else {
    text = "(";
    for (std::size_t i = 0; i < beat.notes.size(); ++i)
      text += (i ? " " : "") + note_text(beat.notes[i]);
    text += ")";
  }
  text += "." + std::to_string(beat.value.type);
  std::string marks;
  const auto mark = [&](const std::string& m) { marks += (marks.empty() ? "" : " ") + m; };
  if (beat.value.dots == 1) mark("d");
  if (beat.value.dots == 2) mark("dd");
  if (beat.value.tuplet) mark("tu " + std::to_string(beat.value.tuplet));
  if (beat.tempo > 0) mark("tempo " + number(beat.tempo));
  return marks.empty() ? text : text + "{" + marks + "}";
}

} // namespace

std::string write_alphatex(const Score& score, const TabWriteOptions& options,
                           TabWriteWarnings* warnings) {
  layout::Layout laid;
  try {
    laid = layout::lay_out(score);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("write_alphatex: ") + e.what());
  }
  if (warnings && laid.moved)
    warnings->push_back(std::to_string(laid.moved) +
                        " onsets or ends moved to the nearest note value that can be written");
  // A fractional tempo in parentheses: bare, "96.5" would read as a beat (fret 96, string 5).
  const std::string tempo = number(laid.bpm);
  std::string out = "\\title " + quoted(options.title) + "\n\\tempo " +
                    (tempo.find('.') == std::string::npos ? tempo : "(" + tempo + ")") + "\n";
  for (std::size_t t = 0; t < laid.tracks.size(); ++t) {
    const layout::LaidTrack& track = laid.tracks[t];
    out += "\\track " + quoted(track.name.empty() ? "Guitar" : track.name) + "\n";
    out += "  \\staff {tabs}\n    \\tuning (";
    for (std::size_t s = 0; s < track.tuning.size(); ++s)
      out += (s ? " " : "") + pitch_name(track.tuning[s]);
    out += ")\n";
    if (track.capo) out += "    \\capo " + std::to_string(track.capo) + "\n";
    const std::size_t voices = track.bars.empty() ? 1 : track.bars.front().voices.size();
    for (std::size_t v = 0; v < voices; ++v) {
      out += "    \\voice\n";
      for (std::size_t b = 0; b < track.bars.size(); ++b) {
        const layout::LaidBar& bar = track.bars[b];
        if (t == 0 && v == 0 &&
            (b == 0 || bar.beats != track.bars[b - 1].beats ||
             bar.beat_type != track.bars[b - 1].beat_type))
          out += "      \\ts (" + std::to_string(bar.beats) + " " + std::to_string(bar.beat_type) +
                 ")\n";
        // A voice silent in this bar has no beats in it, as alphaTab writes one.
        std::string line = "       ";
        for (const layout::LaidBeat& beat : bar.voices[v]) line += " " + beat_text(beat);
        out += line + (b + 1 < track.bars.size() ? " |\n" : "\n");
      }
    }
  }
  return out;
}

} // namespace frethand::io
