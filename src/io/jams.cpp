// GuitarSet JAMS reader (JAMS 0.3 JSON; Xi et al., ISMIR 2018). GuitarSet records each string
// with a hexaphonic pickup: one `note_midi` annotation per string, whose
// annotation_metadata.data_source "0".."5" is the string counted from the LOW E (ours: string 6
// .. 1), with onsets and durations in seconds and fractional MIDI pitches. The fret is
// round(pitch - open string), standard tuning E2 A2 D3 G3 B3 E4, as in marl/GuitarSet
// `visualize/interpreter.py` (tablaturize_jams).
//
// Observations come as a list of {time, duration, value, confidence} or as parallel arrays
// {time: [...], duration: [...], value: [...]}. A pitch below the open string or more than
// kMaxFret above it cannot be played on that string (GuitarSet's trimmed fixtures carry a 120
// placeholder) and is skipped. There are no fingers in JAMS. The `tempo` annotation, if any,
// becomes the tempo map's value; times are the performance's own and do not depend on it.
#include "errors.hpp"
#include "formats.hpp"
#include "json.hpp"
#include "text.hpp"
#include "timing.hpp"

#include <array>
#include <cmath>

namespace frethand::io {
namespace {

constexpr int kMaxFret = 30;
const std::vector<int> kOpenLowToHigh = {40, 45, 50, 55, 59, 64};

class Jams : public JsonDocument {
public:
  using JsonDocument::JsonDocument;

  double seconds(const JsonValue& v, const char* what) const {
    if (v.kind != JsonValue::Kind::number || v.number < 0 || v.number > kMaxSeconds)
      fail(v, std::string(what) + " must be a number of seconds (0 .. 1e6)");
    return v.number;
  }

  // (time, duration, value) triples of an annotation's data, in either JAMS layout.
  std::vector<std::array<const JsonValue*, 3>> observations(const JsonValue& data) const {
    std::vector<std::array<const JsonValue*, 3>> out;
    if (data.kind == JsonValue::Kind::array) {
      for (const JsonValue& o : data.items) {
        if (o.kind != JsonValue::Kind::object) fail(o, "an observation must be an object");
        out.push_back({&member(o, "time", JsonValue::Kind::number, "a number"),
                       &member(o, "duration", JsonValue::Kind::number, "a number"),
                       &member(o, "value", JsonValue::Kind::number, "a number")});
      }
    } else if (data.kind == JsonValue::Kind::object) {
      const JsonValue& t = member(data, "time", JsonValue::Kind::array, "an array");
      const JsonValue& d = member(data, "duration", JsonValue::Kind::array, "an array");
      const JsonValue& v = member(data, "value", JsonValue::Kind::array, "an array");
      if (t.items.size() != d.items.size() || t.items.size() != v.items.size())
        fail(data, "\"time\", \"duration\" and \"value\" differ in length");
      for (std::size_t i = 0; i < t.items.size(); ++i)
        out.push_back({&t.items[i], &d.items[i], &v.items[i]});
    } else {
      fail(data, "\"data\" must be a list of observations or an object of arrays");
    }
    return out;
  }
};

} // namespace

Score read_jams(const std::string& path, const Bytes& bytes, const ReadOptions&) {
  std::string_view text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  if (text.size() >= 3 && text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  const Jams jams(path, text);
  const JsonValue root = parse_json(path, text);
  if (root.kind != JsonValue::Kind::object) jams.fail(root, "a JAMS file is a JSON object");
  const JsonValue& annotations =
      jams.member(root, "annotations", JsonValue::Kind::array, "an array");

  Score score;
  score.tuning.assign(kStandardTuning.begin(), kStandardTuning.end());
  score.track_names = {"GuitarSet"};
  score.track_tunings = {score.tuning};
  bool any_string = false;
  for (const JsonValue& a : annotations.items) {
    if (a.kind != JsonValue::Kind::object) jams.fail(a, "an annotation must be an object");
    const JsonValue* ns = a.find("namespace");
    if (!ns || ns->kind != JsonValue::Kind::string) continue;
    const JsonValue* data = a.find("data");
    if (ns->string == "tempo" && data) {
      const auto obs = jams.observations(*data);
      if (!obs.empty() && obs[0][2]->number >= kMinBpm && obs[0][2]->number <= kMaxBpm)
        score.tempo_map = {TempoChange{0, 0, obs[0][2]->number}};
      continue;
    }
    if (ns->string != "note_midi") continue;
    const JsonValue* meta = a.find("annotation_metadata");
    const JsonValue* source = meta ? meta->find("data_source") : nullptr;
    if (!source || source->kind != JsonValue::Kind::string) continue; // not per string
    const auto index = parse_int(source->string, 0, 5);
    if (!index) jams.fail(*source, "data_source must be a string index \"0\" (low E) to \"5\"");
    any_string = true;
    if (!data) jams.fail(a, "annotation without \"data\"");
    const int open = kOpenLowToHigh[static_cast<std::size_t>(*index)];
    for (const auto& [time, duration, value] : jams.observations(*data)) {
      const double midi = value->number;
      const long fret = std::lround(midi - open);
      if (!std::isfinite(midi) || fret < 0 || fret > kMaxFret) continue; // unplayable here
      Note n;
      n.string = 6 - static_cast<int>(*index);
      n.fret = static_cast<int>(fret);
      n.onset = jams.seconds(*time, "\"time\"");
      n.duration = jams.seconds(*duration, "\"duration\"");
      score.notes.push_back(n);
    }
  }
  if (!any_string)
    jams.fail(annotations, "no per-string note_midi annotation (data_source \"0\"..\"5\")");
  return score;
}

} // namespace frethand::io
