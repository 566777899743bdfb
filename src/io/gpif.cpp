// GPIF ("Guitar Pro Interchange Format", score.gpif) -> Score, for GP6 .gpx and GP7/8 .gp.
// The XML is flat and id-referenced: MasterBars list one Bar id per staff, Bars list Voice ids,
// Voices list Beat ids, Beats list Note ids and name a shared Rhythm. A note's <String> counts
// from 0 at the LOWEST string and <Pitches> lists the tuning low to high; both are turned around
// here (string 1 = highest). Element meanings follow alphaTab 1.8.4's GpifParser, our oracle:
// also for the repeats (<Repeat start end count>), alternate endings (<AlternateEndings>1 2),
// jumps and targets (<Directions><Jump>DaSegnoAlCoda</Jump><Target>Segno</Target>) of a master
// bar and a bar's <SimileMark> (Simple, FirstOfDouble, SecondOfDouble). Slashed beats
// (<Slashed/>, rhythm notation) are read as the notes they hold, which is what they play.
#include "gpif.hpp"

#include "errors.hpp"
#include "formats.hpp"
#include "gp_model.hpp"
#include "zip.hpp"

#include <pugixml.hpp>

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <map>
#include <unordered_map>

namespace frethand::io {
namespace {

using gp::GpBeat;
using gp::GpNote;

// A hostile file can reference one beat from many voices and one voice from many bars; the song
// it unfolds to is bounded here (real scores stay far below).
constexpr std::size_t kMaxBeats = 1u << 20;
constexpr std::size_t kMaxNotes = 1u << 22;
constexpr long kMaxStrings = 32;
constexpr std::size_t kMaxBeatNotes = 64; // a chord on every string, twice over

// alphaTab's _parseIntSafe / _parseFloatSafe: a leading number, else the fallback.
long int_or(const char* text, long fallback) {
  char* end = nullptr;
  const long v = std::strtol(text, &end, 10);
  return end == text ? fallback : v;
}
double float_or(const char* text, double fallback) {
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  return end == text || !std::isfinite(v) ? fallback : v;
}
std::vector<std::string> split(const char* text) {
  std::vector<std::string> out;
  const char* p = text;
  while (*p) {
    while (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r') ++p;
    const char* q = p;
    while (*q && *q != ' ' && *q != '\t' && *q != '\n' && *q != '\r') ++q;
    if (q > p) out.emplace_back(p, q);
    p = q;
  }
  return out;
}
bool ends_with(const std::string& s, const char* suffix) {
  const std::size_t n = std::strlen(suffix);
  return s.size() >= n && s.compare(s.size() - n, n, suffix) == 0;
}

// Tuning "<Pitches>40 45 50 55 59 64</Pitches>" (low to high) as ours (high to low).
std::vector<int> tuning_of(const pugi::xml_node& property) {
  std::vector<int> t;
  for (const std::string& p : split(property.child("Pitches").child_value())) {
    if (t.size() == kMaxStrings) break;
    t.insert(t.begin(), static_cast<int>(int_or(p.c_str(), 0)));
  }
  return t;
}

// Note value name -> denominator for gp::note_value_ticks.
int note_value(const char* name) {
  static const std::pair<const char*, int> values[] = {
      {"Long", -4},   {"DoubleWhole", -2}, {"Whole", 1},  {"Half", 2},
      {"Quarter", 4}, {"Eighth", 8},       {"16th", 16},  {"32nd", 32},
      {"64th", 64},   {"128th", 128},      {"256th", 256}};
  for (const auto& [n, v] : values)
    if (std::strcmp(n, name) == 0) return v;
  return 4;
}

int finger_letter(const char* letter) {
  static const char* letters[] = {"P", "I", "M", "A", "C"}; // pulgar .. chico: thumb .. little
  for (int i = 0; i < 5; ++i)
    if (std::strcmp(letters[i], letter) == 0) return i;
  return -1;
}

class GpifReader {
public:
  GpifReader(const std::string& path, const std::vector<std::uint8_t>& xml) : path_(path) {
    const pugi::xml_parse_result r =
        doc_.load_buffer(xml.data(), xml.size(), pugi::parse_default, pugi::encoding_auto);
    if (!r)
      fail_at_offset(path_, static_cast<std::size_t>(r.offset),
                     std::string("score.gpif: XML error: ") + r.description());
    root_ = doc_.document_element();
    if (std::strcmp(root_.name(), "GPIF") != 0)
      fail(root_, std::string("score.gpif: root element is <") + root_.name() + ">, not <GPIF>");
  }

  gp::GpSong read() {
    song_.path = path_;
    index("Bars", "Bar", bars_);
    index("Voices", "Voice", voices_);
    index("Beats", "Beat", beats_);
    index("Notes", "Note", notes_);
    index("Rhythms", "Rhythm", rhythms_);
    read_master_track();
    for (const pugi::xml_node& m : root_.child("MasterBars").children("MasterBar"))
      read_master_bar(m);
    if (anacrusis_ && !song_.master_bars.empty()) song_.master_bars.front().anacrusis = true;
    read_tempo_automations();
    // build_score gives every staff every bar: bound that before it happens.
    std::size_t staves = 0;
    for (const gp::GpTrack& t : song_.tracks) staves += t.staves.size();
    if (staves * song_.master_bars.size() > kMaxBeats)
      fail(root_, "score.gpif: " + std::to_string(song_.master_bars.size()) + " bars of " +
                      std::to_string(staves) + " staves is more than a score holds");
    return std::move(song_);
  }

private:
  // <Property name="CapoFret"><Fret>N</Fret>: the fret the capo sits at, 0..36.
  int capo_of(const pugi::xml_node& property) const {
    const long fret = int_or(property.child_value("Fret"), 0);
    if (fret < 0 || fret > 36)
      fail(property, "score.gpif: capo at fret " + std::to_string(fret) + ", frets are 0..36");
    return static_cast<int>(fret);
  }
  [[noreturn]] void fail(const pugi::xml_node& at, const std::string& message) const {
    fail_at_offset(path_, static_cast<std::size_t>(std::max<std::ptrdiff_t>(0, at.offset_debug())),
                   message);
  }

  void index(const char* list, const char* item,
             std::unordered_map<std::string, pugi::xml_node>& out) {
    for (const pugi::xml_node& n : root_.child(list).children(item))
      out[n.attribute("id").value()] = n;
  }
  pugi::xml_node lookup(const std::unordered_map<std::string, pugi::xml_node>& map,
                        const std::string& id, const pugi::xml_node& from, const char* what) const {
    const auto it = map.find(id);
    if (it == map.end())
      fail(from, std::string("score.gpif: ") + what + " id '" + id + "' is not defined");
    return it->second;
  }

  void read_master_track() {
    const pugi::xml_node master = root_.child("MasterTrack");
    anacrusis_ = static_cast<bool>(master.child("Anacrusis"));
    std::unordered_map<std::string, pugi::xml_node> tracks;
    index("Tracks", "Track", tracks);
    for (const std::string& id : split(master.child("Tracks").child_value()))
      song_.tracks.push_back(read_track(lookup(tracks, id, master, "track")));
  }

  gp::GpTrack read_track(const pugi::xml_node& node) const {
    gp::GpTrack track;
    track.staves.resize(1);
    for (const pugi::xml_node& c : node.children()) {
      const std::string name = c.name();
      if (name == "Name") track.name = c.child_value();
      if (name == "Instrument") {
        const std::string ref = c.attribute("ref").value();
        if (ends_with(ref, "-gs") || ends_with(ref, "GrandStaff")) track.staves.resize(2);
      }
      if (name == "InstrumentSet" && std::strcmp(c.child_value("Type"), "drumKit") == 0)
        for (gp::GpStaff& s : track.staves) s.percussion = true;
      if ((name == "GeneralMidi" || name == "MidiConnection" || name == "MIDISettings") &&
          std::strcmp(c.attribute("table").value(), "Percussion") == 0)
        for (gp::GpStaff& s : track.staves) s.percussion = true;
      if (name == "Properties")
        for (const pugi::xml_node& p : c.children("Property")) {
          if (std::strcmp(p.attribute("name").value(), "Tuning") == 0)
            for (gp::GpStaff& s : track.staves) s.tuning = tuning_of(p);
          else if (std::strcmp(p.attribute("name").value(), "CapoFret") == 0)
            for (gp::GpStaff& s : track.staves) s.capo = capo_of(p);
        }
      if (name == "Staves") {
        std::size_t i = 0;
        for (const pugi::xml_node& staff : c.children("Staff")) {
          if (track.staves.size() <= i) track.staves.resize(i + 1);
          for (const pugi::xml_node& p : staff.child("Properties").children("Property")) {
            if (std::strcmp(p.attribute("name").value(), "Tuning") == 0 && p.child("Pitches"))
              track.staves[i].tuning = tuning_of(p);
            else if (std::strcmp(p.attribute("name").value(), "CapoFret") == 0)
              track.staves[i].capo = capo_of(p);
          }
          ++i;
        }
      }
    }
    return track;
  }

  // Each master bar lists one bar per staff, track by track; "-1" skips a whole track.
  void read_master_bar(const pugi::xml_node& node) {
    gp::GpMasterBar m;
    const std::string time = node.child_value("Time");
    const std::size_t slash = time.find('/');
    m.numerator = static_cast<int>(std::clamp(int_or(time.c_str(), 4), 0L, 1024L));
    m.denominator = static_cast<int>(std::clamp(
        slash == std::string::npos ? 4 : int_or(time.c_str() + slash + 1, 4), 0L, 1024L));
    read_repeats(node, m);
    song_.master_bars.push_back(m);
    std::size_t track = 0, staff = 0;
    for (const std::string& id : split(node.child_value("Bars"))) {
      if (track >= song_.tracks.size()) break;
      if (id == "-1") {
        ++track;
        continue;
      }
      gp::GpStaff& s = song_.tracks[track].staves[staff];
      read_bar(lookup(bars_, id, node, "bar"), s);
      if (++staff == song_.tracks[track].staves.size()) {
        ++track;
        staff = 0;
      }
    }
  }

  // Repeat, alternate endings and directions of a master bar, as alphaTab's _parseMasterBar.
  static void read_repeats(const pugi::xml_node& node, gp::GpMasterBar& m) {
    if (const pugi::xml_node r = node.child("Repeat")) {
      if (ascii_equal(r.attribute("start").value(), "true")) m.repeat_start = true;
      if (ascii_equal(r.attribute("end").value(), "true") && r.attribute("count"))
        m.repeat_count =
            static_cast<int>(std::clamp(int_or(r.attribute("count").value(), 1), -1L, 1L << 20));
    }
    if (const pugi::xml_node e = node.child("AlternateEndings")) {
      m.endings = 0;
      // alphaTab's 1 << (n - 1) on a 32-bit integer: the shift count wraps at 32.
      for (const std::string& n : split(e.child_value()))
        m.endings |= 1u << (static_cast<unsigned long>(int_or(n.c_str(), 0) - 1) & 31u);
    }
    static const std::pair<const char*, BarMark> targets[] = {{"Coda", BarMark::coda},
                                                              {"DoubleCoda", BarMark::double_coda},
                                                              {"Segno", BarMark::segno},
                                                              {"SegnoSegno", BarMark::segno_segno},
                                                              {"Fine", BarMark::fine}};
    static const std::pair<const char*, BarMark> jumps[] = {
        {"DaCapo", BarMark::da_capo},
        {"DaCapoAlCoda", BarMark::da_capo_al_coda},
        {"DaCapoAlDoubleCoda", BarMark::da_capo_al_double_coda},
        {"DaCapoAlFine", BarMark::da_capo_al_fine},
        {"DaSegno", BarMark::dal_segno},
        {"DaSegnoAlCoda", BarMark::dal_segno_al_coda},
        {"DaSegnoAlDoubleCoda", BarMark::dal_segno_al_double_coda},
        {"DaSegnoAlFine", BarMark::dal_segno_al_fine},
        {"DaSegnoSegno", BarMark::dal_segno_segno},
        {"DaSegnoSegnoAlCoda", BarMark::dal_segno_segno_al_coda},
        {"DaSegnoSegnoAlDoubleCoda", BarMark::dal_segno_segno_al_double_coda},
        {"DaSegnoSegnoAlFine", BarMark::dal_segno_segno_al_fine},
        {"DaCoda", BarMark::to_coda},
        {"DaDoubleCoda", BarMark::to_double_coda}};
    for (const pugi::xml_node& d : node.child("Directions").children()) {
      const bool target = std::strcmp(d.name(), "Target") == 0;
      if (!target && std::strcmp(d.name(), "Jump") != 0) continue;
      const auto* first = target ? std::begin(targets) : std::begin(jumps);
      const auto* last = target ? std::end(targets) : std::end(jumps);
      for (const auto* t = first; t != last; ++t)
        if (std::strcmp(d.child_value(), t->first) == 0) m.marks |= t->second;
    }
  }
  static bool ascii_equal(const char* a, const char* b) {
    for (; *a && *b; ++a, ++b)
      if (std::tolower(static_cast<unsigned char>(*a)) !=
          std::tolower(static_cast<unsigned char>(*b)))
        return false;
    return *a == *b;
  }

  void read_bar(const pugi::xml_node& node, gp::GpStaff& staff) {
    gp::GpBar& bar = staff.bars.emplace_back();
    const std::string simile = node.child_value("SimileMark");
    if (simile == "Simple") bar.simile = Simile::simple;
    if (simile == "FirstOfDouble") bar.simile = Simile::first_of_double;
    if (simile == "SecondOfDouble") bar.simile = Simile::second_of_double;
    for (const std::string& vid : split(node.child_value("Voices"))) {
      // An unused voice slot ("-1") is an empty voice (build_score gives it one empty beat);
      // alphaTab keeps it, so voice indexes match the file's slots.
      gp::GpVoice& voice = bar.voices.emplace_back();
      if (vid == "-1") continue;
      const pugi::xml_node v = lookup(voices_, vid, node, "voice");
      for (const std::string& bid : split(v.child_value("Beats"))) {
        if (bid == "-1") continue;
        if (++beat_count_ > kMaxBeats) fail(v, "score.gpif: more than a million beats");
        // A beat id may be listed many times; it is parsed once per staff (string numbers
        // depend on the staff's tuning).
        auto [it, fresh] = parsed_.try_emplace({&staff, bid});
        if (fresh) it->second = read_beat(lookup(beats_, bid, v, "beat"), staff);
        note_count_ += it->second.notes.size();
        if (note_count_ > kMaxNotes) fail(v, "score.gpif: more than four million notes");
        voice.beats.push_back(it->second);
      }
    }
  }

  GpBeat read_beat(const pugi::xml_node& node, const gp::GpStaff& staff) {
    GpBeat beat;
    const pugi::xml_node rhythm =
        lookup(rhythms_, node.child("Rhythm").attribute("ref").value(), node, "rhythm");
    const int value = note_value(rhythm.child_value("NoteValue"));
    const pugi::xml_node tuplet = rhythm.child("PrimaryTuplet");
    beat.ticks = gp::note_value_ticks(
        value,
        static_cast<int>(int_or(rhythm.child("AugmentationDot").attribute("count").value(), 0)),
        static_cast<int>(std::clamp(int_or(tuplet.attribute("num").value(), -1), -1L, 1L << 20)),
        static_cast<int>(std::clamp(int_or(tuplet.attribute("den").value(), -1), -1L, 1L << 20)));
    beat.whole = value == 1;
    const std::string grace = node.child_value("GraceNotes");
    if (grace == "OnBeat") beat.grace = gp::Grace::on_beat;
    if (grace == "BeforeBeat") beat.grace = gp::Grace::before_beat;
    // A pick stroke mark, else a brush, gives the beat's stroke direction (as alphaTab: anything
    // but Direction "Up" is down).
    bool picked = false;
    for (const pugi::xml_node& p : node.child("Properties").children("Property")) {
      const std::string name = p.attribute("name").value();
      if ((name != "PickStroke" && name != "Brush") || (name == "Brush" && picked)) continue;
      picked = picked || name == "PickStroke";
      beat.pick_stroke =
          std::strcmp(p.child_value("Direction"), "Up") == 0 ? PickStroke::up : PickStroke::down;
    }
    for (const std::string& nid : split(node.child_value("Notes"))) {
      if (nid == "-1") continue;
      if (beat.notes.size() == kMaxBeatNotes)
        fail(node, "score.gpif: a beat with more than " + std::to_string(kMaxBeatNotes) + " notes");
      beat.notes.push_back(read_note(lookup(notes_, nid, node, "note"), staff, beat));
    }
    return beat;
  }

  static GpNote read_note(const pugi::xml_node& node, const gp::GpStaff& staff, GpBeat& beat) {
    GpNote n;
    n.string = 0; // stays out of range (and unlisted) without a <String>
    const auto enabled = [](const pugi::xml_node& p) {
      return static_cast<bool>(p.child("Enable"));
    };
    double bend_origin_value = 0, bend_origin_offset = 0, bend_dest_value = 0,
           bend_dest_offset = 60;
    double bend_middle_value = 0, bend_middle_offset1 = 0, bend_middle_offset2 = 0;
    bool bended = false;
    for (const pugi::xml_node& p : node.child("Properties").children("Property")) {
      const std::string name = p.attribute("name").value();
      const double f = float_or(p.child_value("Float"), 0);
      if (name == "String") {
        // 0 = lowest string; ours count from the highest.
        const long s = int_or(p.child_value("String"), 0);
        n.string = s >= 0 && s < static_cast<long>(staff.tuning.size())
                       ? static_cast<int>(staff.tuning.size()) - static_cast<int>(s)
                       : 0;
      }
      if (name == "Fret")
        n.fret = static_cast<int>(std::clamp(int_or(p.child_value("Fret"), 0), -1L, 99L));
      if (name == "Tapped") beat.techniques |= Technique::tapped;
      if (name == "HarmonicType") {
        const std::string type = p.child_value("HType");
        if (!type.empty() && type != "NoHarmonic" && type != "noharmonic")
          n.techniques |= Technique::harmonic;
      }
      if (name == "Muted" && enabled(p)) n.dead = true;
      if (name == "PalmMuted" && enabled(p)) n.techniques |= Technique::palm_mute;
      if (name == "HopoOrigin" && enabled(p)) n.hopo_origin = true;
      if (name == "Bended") bended = true;
      // GPIF bend values: 100 = a whole tone; offsets 0..100 of the note. Stored as 0..60
      // positions as in GP3-5, converted once below.
      if (name == "BendOriginValue") bend_origin_value = f;
      if (name == "BendOriginOffset") bend_origin_offset = f * 0.6;
      if (name == "BendMiddleValue") bend_middle_value = f;
      if (name == "BendMiddleOffset1") bend_middle_offset1 = f * 0.6;
      if (name == "BendMiddleOffset2") bend_middle_offset2 = f * 0.6;
      if (name == "BendDestinationValue") bend_dest_value = f;
      if (name == "BendDestinationOffset") bend_dest_offset = f * 0.6;
      if (name == "Slide") {
        gp::apply_slide_flags(n, int_or(p.child_value("Flags"), 0));
      }
    }
    if (bended) {
      // Origin, then the middle value at its offsets (alphaTab drops zero offsets and values;
      // a middle value without offsets sits halfway), then the destination.
      const auto point = [&](double offset, double value) {
        n.bend.push_back({offset / 60.0, value / 50.0});
      };
      point(bend_origin_offset, bend_origin_value);
      // (int)(v / 25) != 0 without the cast, which a hostile value would overflow.
      const bool middle = std::abs(bend_middle_value / 25) >= 1.0;
      if (middle && bend_middle_offset1 != 0) point(bend_middle_offset1, bend_middle_value);
      if (middle && bend_middle_offset2 != 0) point(bend_middle_offset2, bend_middle_value);
      if (middle && bend_middle_offset1 == 0 && bend_middle_offset2 == 0)
        point(30, bend_middle_value);
      point(bend_dest_offset, bend_dest_value);
    }
    for (const pugi::xml_node& c : node.children()) {
      const std::string name = c.name();
      if (name == "LetRing") n.techniques |= Technique::let_ring;
      if (name == "Tie" && std::strcmp(c.attribute("destination").value(), "true") == 0)
        n.tie_destination = true;
      if (name == "Vibrato" && (std::strcmp(c.child_value(), "Slight") == 0 ||
                                std::strcmp(c.child_value(), "Wide") == 0))
        n.techniques |= Technique::vibrato;
      if (name == "LeftFingering") n.finger = finger_letter(c.child_value());
      if (name == "RightFingering") n.right_finger = finger_letter(c.child_value());
    }
    return n;
  }

  // Tempo automations of the master track: "<Value>bpm unit</Value>", the unit a note value
  // (1 eighth, 2 quarter, 3 dotted quarter, 4 half, 5 dotted half) the bpm counts; as quarters.
  void read_tempo_automations() {
    static const double per_quarter[] = {1, 0.5, 1, 1.5, 2, 3};
    for (const pugi::xml_node& a :
         root_.child("MasterTrack").child("Automations").children("Automation")) {
      if (std::strcmp(a.child_value("Type"), "Tempo") != 0) continue;
      const long bar = a.child("Bar") ? int_or(a.child_value("Bar"), 0) : -1;
      if (bar < 0 || bar >= static_cast<long>(song_.master_bars.size())) continue;
      const std::vector<std::string> value = split(a.child("Value").text().get());
      const double bpm = value.empty() ? 0 : float_or(value[0].c_str(), 0);
      long unit = value.size() > 1 ? int_or(value[1].c_str(), 0) : 1;
      if (unit < 1 || unit > 5) unit = 2;
      song_.master_bars[static_cast<std::size_t>(bar)].tempos.push_back(
          {bpm * per_quarter[unit], float_or(a.child_value("Position"), 0)});
    }
  }

  std::string path_;
  pugi::xml_document doc_;
  pugi::xml_node root_;
  std::unordered_map<std::string, pugi::xml_node> bars_, voices_, beats_, notes_, rhythms_;
  bool anacrusis_ = false;
  std::size_t beat_count_ = 0, note_count_ = 0;
  std::map<std::pair<const gp::GpStaff*, std::string>, GpBeat> parsed_;
  gp::GpSong song_;
};

} // namespace

Score read_gpif(const std::string& path, const std::vector<std::uint8_t>& xml) {
  return gp::build_score(GpifReader(path, xml).read());
}

// GP7/8: a zip whose score.gpif alphaTab takes from any folder (the last entry of that name).
Score read_gp7(const std::string& path, const Bytes& bytes, const ReadOptions&) {
  std::string entry;
  for (const std::string& name : zip_entry_names(bytes, path))
    if (name == "score.gpif" || ends_with(name, "/score.gpif")) entry = name;
  if (entry.empty()) fail_at_offset(path, 0, "no score.gpif in the Guitar Pro 7/8 archive");
  return read_gpif(path, zip_extract(bytes, entry, path));
}

} // namespace frethand::io
