// The notes JSON (notes_json.hpp): the writer, and its reader for read_score_from_bytes
// (formats.hpp), which takes back exactly what the writer writes.
#include "errors.hpp"
#include "formats.hpp"
#include "json.hpp"
#include "text.hpp"
#include "timing.hpp"

#include <frethand/io/notes_json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <iterator>

namespace frethand::io {
namespace {
// Nine significant digits: nanosecond-level for times under a second, far inside the 1 ms the
// alphaTab comparison allows.
void append_number(std::string& out, double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  out += buf;
}
} // namespace

std::vector<const char*> technique_names(Technique set) {
  std::vector<const char*> names;
  for (std::uint32_t bit = 1; bit <= static_cast<std::uint32_t>(Technique::tie_origin); bit <<= 1)
    if (has(set, static_cast<Technique>(bit)))
      names.push_back(technique_name(static_cast<Technique>(bit)));
  return names;
}

std::string notes_json(const Score& score) {
  std::string out = "{\"tuning\":[";
  for (std::size_t i = 0; i < score.tuning.size(); ++i) {
    if (i) out += ',';
    out += std::to_string(score.tuning[i]);
  }
  out += "],\"track_tunings\":[";
  for (std::size_t t = 0; t < score.track_tunings.size(); ++t) {
    out += t ? ",[" : "[";
    for (std::size_t i = 0; i < score.track_tunings[t].size(); ++i)
      out += (i ? "," : "") + std::to_string(score.track_tunings[t][i]);
    out += ']';
  }
  out += ']';
  // Written where a track has a capo (tab_pitch() adds it), so files without one stay as before.
  if (std::any_of(score.track_capos.begin(), score.track_capos.end(), [](int c) { return c; })) {
    out += ",\"track_capos\":[";
    for (std::size_t t = 0; t < score.track_capos.size(); ++t)
      out += (t ? "," : "") + std::to_string(score.track_capos[t]);
    out += ']';
  }
  out += ",\"tempo_bpm\":";
  append_number(out, score.initial_bpm());
  out += ",\"played_bars\":[";
  for (std::size_t i = 0; i < score.played_bars.size(); ++i)
    out += (i ? "," : "") + std::to_string(score.played_bars[i].bar);
  out += ']';
  out += ",\"notes\":[";
  for (std::size_t i = 0; i < score.notes.size(); ++i) {
    const Note& n = score.notes[i];
    if (i) out += ',';
    out += "{\"string\":" + std::to_string(n.string) + ",\"fret\":" + std::to_string(n.fret) +
           ",\"pitch\":" + std::to_string(n.pitch) + ",\"onset\":";
    append_number(out, n.onset);
    out += ",\"duration\":";
    append_number(out, n.duration);
    out += ",\"finger\":" + (n.finger ? std::to_string(*n.finger) : std::string("null")) +
           ",\"track\":" + std::to_string(n.track) + ",\"bar\":" + std::to_string(n.bar);
    // The right hand's marks only where written, so files without them read as before.
    if (n.right_finger) out += ",\"right_finger\":" + std::to_string(*n.right_finger);
    if (n.pick_stroke != PickStroke::none)
      out += ",\"pick_stroke\":\"" + std::string(pick_stroke_name(n.pick_stroke)) + '"';
    out += ",\"techniques\":[";
    bool first = true;
    for (const char* name : technique_names(n.techniques)) {
      out += first ? "\"" : ",\"";
      out += name;
      out += '"';
      first = false;
    }
    out += "]}";
  }
  out += "]}\n";
  return out;
}

namespace {

// Limits on what a file may claim, so that hostile numbers cannot reach an int cast or make
// times unbounded: the widest any of our readers accepts (GPIF: 32 strings; MusicXML and
// alphaTex: fret 99), MIDI pitches, and the JAMS reader's time bound.
constexpr double kMaxStrings = 32;
constexpr double kMaxFret = 99;
constexpr double kMaxMidi = 127;
constexpr double kMaxIndex = 1e7; // tracks and bars

using Kind = JsonValue::Kind;

class NotesJson : public JsonDocument {
public:
  using JsonDocument::JsonDocument;

  // A whole number in [lo, hi], checked before the cast so that no value is out of int range.
  int integer(const JsonValue& v, double lo, double hi, const std::string& what) const {
    if (v.kind != Kind::number || v.number != std::floor(v.number) || v.number < lo ||
        v.number > hi)
      fail(v, what + " must be a whole number " + range(lo, hi));
    return static_cast<int>(v.number);
  }
  double number(const JsonValue& v, double lo, double hi, const std::string& what) const {
    // The parser refuses numbers that overflow to infinity; the range check still guards NaN.
    if (v.kind != Kind::number || !(v.number >= lo && v.number <= hi))
      fail(v, what + " must be a number " + range(lo, hi));
    return v.number;
  }
  std::vector<int> tuning(const JsonValue& v, const std::string& what, bool may_be_empty) const {
    if (v.kind != Kind::array) fail(v, what + " must be an array of MIDI pitches");
    if ((v.items.empty() && !may_be_empty) || v.items.size() > kMaxStrings)
      fail(v, what + " must have " + (may_be_empty ? "0" : "1") + " .. " +
                  std::to_string(static_cast<int>(kMaxStrings)) + " strings");
    std::vector<int> out;
    for (const JsonValue& p : v.items) out.push_back(integer(p, 0, kMaxMidi, "a MIDI pitch"));
    return out;
  }
  Technique technique(const JsonValue& v) const {
    if (v.kind != Kind::string) fail(v, "a technique must be a name in quotes");
    for (std::uint32_t bit = 1; bit <= static_cast<std::uint32_t>(Technique::tie_origin); bit <<= 1)
      if (v.string == technique_name(static_cast<Technique>(bit)))
        return static_cast<Technique>(bit);
    fail(v, "unknown technique \"" + v.string + "\"");
  }

private:
  static std::string range(double lo, double hi) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "(%g .. %g)", lo, hi);
    return buf;
  }
};

} // namespace

Score read_notes_json(const std::string& path, const Bytes& bytes, const ReadOptions&) {
  std::string_view text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  if (text.size() >= 3 && text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  const NotesJson doc(path, text);
  const JsonValue root = parse_json(path, text);
  if (root.kind != Kind::object) doc.fail(root, "a notes JSON file is a JSON object");

  Score score;
  score.tuning =
      doc.tuning(doc.member(root, "tuning", Kind::array, "an array"), "\"tuning\"", false);
  for (const JsonValue& t :
       doc.member(root, "track_tunings", Kind::array, "an array of tunings").items)
    score.track_tunings.push_back(doc.tuning(t, "a track's tuning", true)); // empty: no strings
  if (const JsonValue* capos =
          doc.optional_member(root, "track_capos", Kind::array, "an array of capo frets"))
    for (const JsonValue& c : capos->items)
      score.track_capos.push_back(doc.integer(c, 0, kMaxFret, "a track's capo fret"));
  // Track names are not in the JSON; --track counts tracks by their names (reader.cpp).
  score.track_names.assign(std::max<std::size_t>(score.track_tunings.size(), 1), "");
  const JsonValue& bpm = doc.member(root, "tempo_bpm", Kind::number, "a number");
  score.tempo_map = {TempoChange{0, 0, doc.number(bpm, kMinBpm, kMaxBpm, "\"tempo_bpm\"")}};
  // The JSON keeps which bars were played, not when: the notes carry their own times.
  for (const JsonValue& b :
       doc.member(root, "played_bars", Kind::array, "an array of bar indices").items)
    score.played_bars.push_back({doc.integer(b, 0, kMaxIndex, "a played bar"), 0, 0});

  for (const JsonValue& o : doc.member(root, "notes", Kind::array, "an array").items) {
    if (o.kind != Kind::object) doc.fail(o, "a note must be an object");
    Note n;
    n.track =
        doc.integer(doc.member(o, "track", Kind::number, "a number"), 0, kMaxIndex, "\"track\"");
    if (!score.track_tunings.empty() &&
        static_cast<std::size_t>(n.track) >= score.track_tunings.size())
      doc.fail(o, "track " + std::to_string(n.track) + " is not in \"track_tunings\" (" +
                      std::to_string(score.track_tunings.size()) + " tracks)");
    if (score.track_tunings.empty() && n.track != 0)
      doc.fail(o, "track " + std::to_string(n.track) + " without \"track_tunings\"");
    // A note's string counts on its own track's tuning, which may differ from "tuning".
    const std::vector<int>& strings =
        score.track_tunings.empty() ? score.tuning : score.track_tunings[n.track];
    // A pitch-only note has string 0 (or no string) and fret 0 (or none): no place on the neck yet.
    const JsonValue* pitch = doc.optional_member(o, "pitch", Kind::number, "a number");
    if (pitch) n.pitch = doc.integer(*pitch, -1, kMaxMidi, "\"pitch\" (MIDI, or -1: unknown)");
    const JsonValue* string = doc.optional_member(o, "string", Kind::number, "a number");
    if (!string && n.pitch < 0) doc.fail(o, "missing \"string\" (or a \"pitch\")");
    n.string = string ? doc.integer(*string, n.pitch < 0 ? 1 : 0, kMaxStrings, "\"string\"") : 0;
    if (static_cast<std::size_t>(n.string) > strings.size())
      doc.fail(*string, "string " + std::to_string(n.string) + " is out of range for the " +
                            std::to_string(strings.size()) + "-string tuning of track " +
                            std::to_string(n.track));
    const JsonValue* fret = doc.optional_member(o, "fret", Kind::number, "a number");
    if (!fret && n.has_tab()) doc.fail(o, "missing \"fret\"");
    if (fret) n.fret = doc.integer(*fret, 0, n.has_tab() ? kMaxFret : 0, "\"fret\"");
    if (pitch && n.pitch >= 0 && n.has_tab() && n.pitch != tab_pitch(score, n))
      doc.fail(*pitch, "pitch " + std::to_string(n.pitch) + " is not string " +
                           std::to_string(n.string) + " fret " + std::to_string(n.fret) + " (" +
                           std::to_string(tab_pitch(score, n)) + ") on track " +
                           std::to_string(n.track) + "'s tuning" +
                           (capo_of_track(score, n.track) ? " and capo" : ""));
    n.onset = doc.number(doc.member(o, "onset", Kind::number, "a number"), 0, kMaxSeconds,
                         "\"onset\" (seconds)");
    n.duration = doc.number(doc.member(o, "duration", Kind::number, "a number"), 0, kMaxSeconds,
                            "\"duration\" (seconds)");
    const JsonValue* finger = o.find("finger");
    if (!finger) doc.fail(o, "missing \"finger\"");
    if (finger->kind != Kind::null) n.finger = doc.integer(*finger, 0, 4, "\"finger\" (or null)");
    n.bar = doc.integer(doc.member(o, "bar", Kind::number, "a number"), -1, kMaxIndex, "\"bar\"");
    if (const JsonValue* right = doc.optional_member(o, "right_finger", Kind::number, "a number"))
      n.right_finger = doc.integer(*right, 0, 4, "\"right_finger\"");
    if (const JsonValue* stroke =
            doc.optional_member(o, "pick_stroke", Kind::string, "\"down\", \"up\" or \"none\"")) {
      const PickStroke strokes[] = {PickStroke::none, PickStroke::down, PickStroke::up};
      const auto known = std::find_if(std::begin(strokes), std::end(strokes), [&](PickStroke k) {
        return stroke->string == pick_stroke_name(k);
      });
      if (known == std::end(strokes))
        doc.fail(*stroke, "\"pick_stroke\" must be \"down\", \"up\" or \"none\"");
      n.pick_stroke = *known;
    }
    for (const JsonValue& t : doc.member(o, "techniques", Kind::array, "an array").items)
      n.techniques |= doc.technique(t);
    score.notes.push_back(n);
  }
  return score;
}

} // namespace frethand::io
