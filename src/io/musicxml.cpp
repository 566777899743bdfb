// MusicXML reader (.xml / .musicxml, and .mxl = zip with META-INF/container.xml), partwise and
// timewise. Reads the notes of TAB staves: a staff whose <staff-details> carries <staff-tuning>,
// notes with <technical><string>/<fret> (MusicXML string 1 = highest, as ours). A part without
// a TAB staff gives pitch-only notes (Note::string 0) from <pitch><step><alter><octave>, at the
// sounding pitch as alphaTab reads it: <transpose> (<chromatic> + 12 <octave-change>, per staff
// or for all) is added, so a guitar part written an octave up with <octave-change>-1 sounds where
// it should; a clef's octave change only moves the notes on the page. Fractional <alter> is cut
// to whole semitones, as alphaTab does; <unpitched> notes are not read. Such a part gets the
// standard guitar tuning for a string assignment to place its notes in.
//
// Timing: <duration> in <divisions> per quarter (fractional divisions allowed), <chord/>,
// <backup>/<forward>; a note without <duration> is timed from <type>, <dot> and
// <time-modification>. Each measure lasts its time signature (4/4 if none), as alphaTab lays bars;
// an implicit (pickup) measure lasts what it holds. Tempo from <sound tempo> (or <metronome>),
// stepwise at its position. Repeats, endings and jumps are recorded in the bar table
// (Score::bars) as alphaTab reads them: <barline><repeat direction="forward|backward" times>
// (times defaults to 2), <ending number="1, 2" type>, whose passes also hold for the measures
// after a start until its stop; jumps and targets from <sound dacapo|dalsegno|tocoda|fine|segno|
// coda> (a plain D.C. / D.S., as alphaTab: MusicXML has no "al Fine") and <direction-type>
// <segno/> / <coda/>. alphaTab reads <sound> jumps only as children of <measure>; we also read
// them inside <direction>, where most files put them (docs/reader_differences.md).
// Grace notes as alphaTab times them: one grace note lasts a 32nd, two a 64th each, three or
// more a 128th each; <grace/> plays on the beat (delaying and shortening its principal note),
// <grace slash="yes"/> or make-time before it (shortening the beat before in the same voice).
// Simile bars as alphaTab reads them: <measure-style [number]><measure-repeat type="start">N
// </measure-repeat></measure-style> before the measure's first note marks that measure (on staff
// `number`, or on all staves) as a repeat of the bar before it (N = 1), or it and the next one
// as a repeat of the two bars before them (N = 2), wherever its stop stands; the notes written in a
// marked measure do not sound, the repeated bar's do (simile.hpp). alphaTab takes N from the
// slashes attribute; we take it from the text, as the schema says, and from slashes where the text
// is empty (docs/reader_differences.md). A repeat of more bars is no simile: its measures play as
// written.
#include "errors.hpp"
#include "formats.hpp"
#include "simile.hpp"
#include "text.hpp"
#include "timing.hpp"
#include "zip.hpp"

#include <pugixml.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iterator>
#include <map>
#include <set>
#include <tuple>

namespace frethand::io {
namespace {

constexpr int kMaxStrings = 16;
constexpr int kMaxFret = 99;
constexpr double kMaxDivisions = 1e6;
constexpr double kMaxQuarters = 1e7; // ~ 58 days at 120 BPM: beyond any real score

class Doc {
public:
  Doc(const std::string& path, const Bytes& bytes) : path_(path), bytes_(bytes) {
    const pugi::xml_parse_result r =
        doc_.load_buffer(bytes.data(), bytes.size(), pugi::parse_default, pugi::encoding_utf8);
    if (!r) fail_offset(static_cast<std::size_t>(r.offset), r.description());
  }
  pugi::xml_node root() const { return doc_.document_element(); }
  // Points at the element's '<' (pugixml's offset is that of its name).
  [[noreturn]] void fail(const pugi::xml_node& node, const std::string& msg) const {
    std::size_t at = static_cast<std::size_t>(std::max<std::ptrdiff_t>(0, node.offset_debug()));
    if (at > 0 && at <= bytes_.size() && bytes_[at - 1] == '<') --at;
    fail_offset(at, msg);
  }
  [[noreturn]] void fail_offset(std::size_t offset, const std::string& msg) const {
    const std::string_view text(reinterpret_cast<const char*>(bytes_.data()), bytes_.size());
    const LineCol at = line_col(text, offset);
    fail_at_line(path_, at.line, at.column, msg);
  }
  long integer(const pugi::xml_node& node, long lo, long hi, const char* what) const {
    const auto v = parse_int(node.child_value(), lo, hi);
    if (!v)
      fail(node, std::string("bad ") + what + " '" + node.child_value() +
                     "' (expected an integer " + std::to_string(lo) + ".." + std::to_string(hi) +
                     ")");
    return *v;
  }
  // The integer attribute `name` of `element`, in lo..hi; `absent` where it is not written.
  long integer_attribute(const pugi::xml_node& element, const char* name, long lo, long hi,
                         long absent, const char* expected) const {
    const pugi::xml_attribute a = element.attribute(name);
    if (!a) return absent;
    const auto v = parse_int(a.value(), lo, hi);
    if (!v)
      fail(element, std::string("bad <") + element.name() + " " + name + "=\"" + a.value() +
                        "\"> (expected " + expected + ")");
    return *v;
  }
  double decimal(const char* text, const pugi::xml_node& where, double lo, double hi,
                 const char* what) const {
    const auto v = parse_decimal(text, lo, hi);
    if (!v) fail(where, std::string("bad ") + what + " '" + text + "'");
    return *v;
  }

private:
  const std::string& path_;
  const Bytes& bytes_;
  pugi::xml_document doc_;
};

int step_semitone(char step) {
  static const char* const names = "CDEFGAB";
  static const int semis[] = {0, 2, 4, 5, 7, 9, 11};
  const char* p = std::strchr(names, step);
  return p && step ? semis[p - names] : -1;
}

// Quarter notes of a <type> name (whole = 4), or a negative value when unknown.
double type_quarters(const std::string& type) {
  static const std::pair<const char*, double> table[] = {
      {"maxima", 32},       {"long", 16},         {"breve", 8},        {"whole", 4},
      {"half", 2},          {"quarter", 1},       {"eighth", 0.5},     {"16th", 0.25},
      {"32nd", 0.125},      {"64th", 0.0625},     {"128th", 1.0 / 32}, {"256th", 1.0 / 64},
      {"512th", 1.0 / 128}, {"1024th", 1.0 / 256}};
  for (const auto& [name, q] : table)
    if (type == name) return q;
  return -1;
}

struct PendingNote {
  Note note;
  int staff = 1;
  double start_q = 0, end_q = 0;
  bool pitch_only = false; // a note of a staff without tab, kept only if its part has no TAB staff
};

// One part's measures: (measure element, element holding the music) — the same element in
// partwise files, the <part> inside the <measure> in timewise files.
using MeasureList = std::vector<std::pair<pugi::xml_node, pugi::xml_node>>;

// What the parts share: the bar table, and the signs that run on from one measure to the next
// (alphaTab keeps them across parts too): an ending, and the simile signs still to mark a
// measure (the sign for all staves, and per staff number).
struct BarTable {
  std::vector<Bar> bars;
  std::uint32_t open_ending = 0;
  Simile simile_all_staves = Simile::none;
  std::map<int, Simile> simile_per_staff;
};

class PartReader {
public:
  PartReader(const Doc& doc, int track, TempoMap& tempo, std::vector<PendingNote>& out,
             BarTable& table, const MeasureList& measures)
      : doc_(doc), track_(track), tempo_(tempo), out_(out), table_(table), measures_(measures) {}

  // Reads the part's next measure; false once all are read.
  bool read_next() {
    if (bar_ >= measures_.size()) return false;
    read_measure(measures_[bar_].first, measures_[bar_].second);
    ++bar_;
    return true;
  }
  // After the last measure: a part with a TAB staff keeps its tabbed notes only, also where the
  // staff's tuning comes after some pitch-only notes; a part without keeps its pitches.
  void keep_tab_or_pitches() {
    if (staff_tuning_.empty()) return;
    out_.erase(std::remove_if(
                   out_.begin(), out_.end(),
                   [&](const PendingNote& p) { return p.note.track == track_ && p.pitch_only; }),
               out_.end());
    pitched_ = false;
  }
  // After keep_tab_or_pitches(): the simile bars sound the bars they repeat. Their own notes are
  // dropped and the repeated bar's notes copied in, moved by the distance between the two bars.
  void expand_simile_bars() {
    std::map<std::pair<int, std::size_t>, std::vector<std::size_t>> written; // (staff, bar)
    std::set<int> staves;
    for (std::size_t i = 0; i < out_.size(); ++i)
      if (out_[i].note.track == track_) {
        written[{out_[i].staff, static_cast<std::size_t>(out_[i].note.bar)}].push_back(i);
        staves.insert(out_[i].staff);
      }
    std::vector<bool> silent(out_.size(), false);
    const std::size_t written_count = out_.size();
    for (const int staff : staves) {
      const std::vector<std::size_t> sources =
          simile_sources(bar_, [&](std::size_t i) { return simile_mark(staff, i); });
      for (std::size_t b = 0; b < bar_; ++b) {
        const std::size_t source = sources[b];
        if (source == b) continue;
        if (const auto own = written.find({staff, b}); own != written.end())
          for (const std::size_t i : own->second) silent[i] = true;
        const auto repeated = written.find({staff, source});
        if (repeated == written.end()) continue;
        const double moved = table_.bars[b].quarter_position - table_.bars[source].quarter_position;
        for (const std::size_t i : repeated->second) {
          PendingNote copy = out_[i];
          copy.note.bar = static_cast<int>(b);
          copy.start_q += moved;
          copy.end_q += moved;
          out_.push_back(std::move(copy));
        }
        if (out_.size() > kMaxScoreNotes)
          doc_.fail(measures_[b].first, "more than " + std::to_string(kMaxScoreNotes) +
                                            " notes (simile bars repeat too much)");
      }
    }
    std::size_t kept = 0;
    for (std::size_t i = 0; i < out_.size(); ++i)
      if (i >= written_count || !silent[i]) out_[kept++] = std::move(out_[i]);
    out_.resize(kept);
  }
  // The first TAB staff's tuning; the standard one for a part of pitch-only notes.
  std::vector<int> first_tuning() const {
    if (pitched_) return {kStandardTuning.begin(), kStandardTuning.end()};
    return staff_tuning_.empty() ? std::vector<int>{} : staff_tuning_.begin()->second;
  }
  // The capo of that staff, 0 for none.
  int first_capo() const {
    if (staff_tuning_.empty()) return 0;
    const auto it = staff_capo_.find(staff_tuning_.begin()->first);
    return it == staff_capo_.end() ? 0 : it->second;
  }

private:
  Bar& bar() { return table_.bars[bar_]; }

  void read_measure(const pugi::xml_node& measure, const pugi::xml_node& music) {
    cursor_ = 0;
    double longest = 0;
    last_start_ = 0;
    music_started_ = false;
    const bool new_bar = table_.bars.size() <= bar_;
    if (new_bar) table_.bars.resize(bar_ + 1);
    bar().endings = table_.open_ending;
    std::vector<pugi::xml_node> barlines;
    for (const pugi::xml_node& child : music.children()) {
      const std::string name = child.name();
      if (name == "attributes") {
        read_attributes(child);
      } else if (name == "backup") {
        cursor_ -= duration_of(child);
        if (cursor_ < -1e-9) doc_.fail(child, "<backup> before the start of the measure");
        cursor_ = std::max(cursor_, 0.0);
      } else if (name == "forward") {
        cursor_ += duration_of(child);
      } else if (name == "direction") {
        read_direction(child);
      } else if (name == "sound") {
        read_sound(child);
      } else if (name == "note") {
        read_note(child);
      } else if (name == "barline") {
        barlines.push_back(child);
      }
      longest = std::max(longest, cursor_);
    }
    for (const pugi::xml_node& b : barlines) read_barline(b);
    mark_simile_bar();
    const bool pickup = std::strcmp(measure.attribute("implicit").value(), "yes") == 0;
    const double length = pickup ? longest : beats_ * 4.0 / beat_type_;
    if (new_bar) {
      bar().quarter_position = measure_start_;
      bar().quarters = length;
    }
    measure_start_ += length;
    if (measure_start_ > kMaxQuarters) doc_.fail(measure, "score too long");
  }

  // Repeat signs and volta brackets, read after the measure's music as alphaTab does.
  void read_barline(const pugi::xml_node& barline) {
    for (const pugi::xml_node& c : barline.children()) {
      const std::string name = c.name();
      if (name == "repeat") {
        const std::string direction = c.attribute("direction").value();
        const int times = static_cast<int>(doc_.integer_attribute(
            c, "times", 0, 10000, 2, "the number of times played, 0..10000"));
        if (direction == "backward")
          bar().repeat_count = times;
        else if (direction == "forward")
          bar().repeat_start = true;
        else
          doc_.fail(c, "bad <repeat direction=\"" + direction + "\"> (forward or backward)");
      } else if (name == "ending") {
        // number="1, 2": the passes the ending is played on. alphaTab keeps passes 1..8 and
        // reads an empty number (which the schema allows) as pass 1.
        const std::string numbers = c.attribute("number").value();
        const bool unnumbered = numbers.find_first_not_of(' ') == std::string::npos;
        std::uint32_t passes = unnumbered ? 1u : 0u;
        std::size_t from = 0;
        while (!unnumbered && from <= numbers.size()) {
          const std::size_t comma = std::min(numbers.find(',', from), numbers.size());
          const auto pass = parse_int(std::string_view(numbers).substr(from, comma - from), 1, 100);
          if (!pass)
            doc_.fail(c, "bad <ending number=\"" + numbers +
                             "\"> (expected the passes it is played on, such as \"1, 2\")");
          if (*pass <= 8) passes |= 1u << (*pass - 1);
          from = comma + 1;
        }
        bar().endings = passes;
        const std::string type = c.attribute("type").value();
        if (type == "start")
          table_.open_ending |= passes;
        else if (type == "stop" || type == "discontinue")
          table_.open_ending &= ~passes;
      }
    }
  }

  // <measure-style [number]><measure-repeat type="start|stop">: a start sets the simile sign
  // that marks the measure, on one staff or on all, a stop clears it. alphaTab reads it only before
  // the measure's first note; later in the measure it changes nothing (but is still checked).
  void read_measure_style(const pugi::xml_node& style) {
    for (const pugi::xml_node& repeat : style.children("measure-repeat")) {
      const std::string type = repeat.attribute("type").value();
      if (type != "start" && type != "stop")
        doc_.fail(repeat, "bad <measure-repeat type=\"" + type + "\"> (start or stop)");
      const Simile sign = type == "start" ? repeated_bars(repeat) : Simile::none;
      if (music_started_) continue;
      const int staff =
          static_cast<int>(doc_.integer_attribute(style, "number", 1, 64, 0, "a staff, 1..64"));
      if (staff == 0)
        table_.simile_all_staves = sign;
      else if (sign == Simile::none)
        table_.simile_per_staff.erase(staff);
      else
        table_.simile_per_staff[staff] = sign;
    }
  }

  // The sign a <measure-repeat type="start"> gives its first measure: the number of bars it
  // repeats is its text, or where that is empty its slashes (default 1).
  Simile repeated_bars(const pugi::xml_node& repeat) const {
    long bars = doc_.integer_attribute(repeat, "slashes", 1, 1000, 1, "a positive integer");
    const std::string text = repeat.child_value();
    if (text.find_first_not_of(" \t\r\n") != std::string::npos) {
      const auto v = parse_int(text, 1, 1000);
      if (!v)
        doc_.fail(repeat, "bad <measure-repeat> '" + text +
                              "' (expected the number of bars repeated, 1 or more)");
      bars = *v;
    }
    return bars == 1 ? Simile::simple : bars == 2 ? Simile::first_of_double : Simile::none;
  }

  // At the end of a measure, as alphaTab: the pending signs mark it; a two-bar sign goes on to
  // mark the next measure as the second of its two.
  void mark_simile_bar() {
    const auto next = [](Simile s) {
      return s == Simile::first_of_double ? Simile::second_of_double : Simile::none;
    };
    if (table_.simile_all_staves != Simile::none) {
      set_mark(simile_all_, table_.simile_all_staves);
      table_.simile_all_staves = next(table_.simile_all_staves);
    }
    for (auto it = table_.simile_per_staff.begin(); it != table_.simile_per_staff.end();) {
      set_mark(simile_staff_[it->first], it->second);
      it->second = next(it->second);
      it = it->second == Simile::none ? table_.simile_per_staff.erase(it) : std::next(it);
    }
  }
  void set_mark(std::vector<Simile>& marks, Simile sign) const {
    if (marks.size() <= bar_) marks.resize(bar_ + 1, Simile::none);
    marks[bar_] = sign;
  }
  // A staff's own sign wins over the one for all staves (alphaTab sets it last).
  Simile simile_mark(int staff, std::size_t b) const {
    if (const auto own = simile_staff_.find(staff);
        own != simile_staff_.end() && b < own->second.size() && own->second[b] != Simile::none)
      return own->second[b];
    return b < simile_all_.size() ? simile_all_[b] : Simile::none;
  }

  // <sound> jump attributes and <direction-type> targets.
  void read_jumps(const pugi::xml_node& sound) {
    const auto said = [&](const char* attribute) {
      const pugi::xml_attribute a = sound.attribute(attribute);
      return a && std::strcmp(a.value(), "no") != 0;
    };
    if (said("coda")) bar().marks |= BarMark::coda;
    if (said("tocoda")) bar().marks |= BarMark::to_coda;
    if (said("dacapo")) bar().marks |= BarMark::da_capo;
    if (said("dalsegno")) bar().marks |= BarMark::dal_segno;
    if (said("fine")) bar().marks |= BarMark::fine;
    if (said("segno")) bar().marks |= BarMark::segno;
  }

  double duration_of(const pugi::xml_node& node) const {
    const pugi::xml_node d = node.child("duration");
    if (!d) doc_.fail(node, std::string("<") + node.name() + "> without <duration>");
    return doc_.decimal(d.child_value(), d, 0, kMaxQuarters * kMaxDivisions, "duration") /
           divisions_;
  }

  void read_attributes(const pugi::xml_node& attributes) {
    if (const pugi::xml_node d = attributes.child("divisions"))
      divisions_ = doc_.decimal(d.child_value(), d, 1e-6, kMaxDivisions, "divisions");
    if (const pugi::xml_node time = attributes.child("time")) {
      // Composite signatures ("3+2") add up.
      if (const pugi::xml_node beats = time.child("beats")) {
        int sum = 0;
        std::string text = beats.child_value();
        std::size_t from = 0;
        while (from <= text.size()) {
          const std::size_t plus = std::min(text.find('+', from), text.size());
          const auto part = parse_int(std::string_view(text).substr(from, plus - from), 1, 256);
          if (!part) doc_.fail(beats, "bad <beats> '" + text + "'");
          sum += static_cast<int>(*part);
          if (sum > 4096) doc_.fail(beats, "time signature too long");
          from = plus + 1;
        }
        beats_ = sum;
      }
      if (const pugi::xml_node type = time.child("beat-type"))
        beat_type_ = static_cast<int>(doc_.integer(type, 1, 1024, "<beat-type>"));
    }
    for (const pugi::xml_node& details : attributes.children("staff-details")) {
      const long staff = doc_.integer_attribute(details, "number", 1, 64, 1, "a staff, 1..64");
      read_tuning(details, static_cast<int>(staff));
    }
    for (const pugi::xml_node& style : attributes.children("measure-style"))
      read_measure_style(style);
    for (const pugi::xml_node& transpose : attributes.children("transpose")) {
      const int semitones =
          static_cast<int>(doc_.integer(transpose.child("chromatic"), -127, 127, "<chromatic>")) +
          12 * static_cast<int>(
                   transpose.child("octave-change")
                       ? doc_.integer(transpose.child("octave-change"), -10, 10, "<octave-change>")
                       : 0);
      const long staff = doc_.integer_attribute(transpose, "number", 1, 64, 0, "a staff, 1..64");
      if (staff == 0)
        transpose_all_ = semitones, transpose_.clear();
      else
        transpose_[static_cast<int>(staff)] = semitones;
    }
  }

  // The sounding MIDI pitch of <pitch> on `staff`: written pitch plus the staff's <transpose>.
  int sounding_pitch(const pugi::xml_node& pitch, int staff) const {
    const std::string step = pitch.child_value("step");
    const int semi = step.size() == 1 ? step_semitone(step[0]) : -1;
    if (semi < 0) doc_.fail(pitch, "bad <step> '" + step + "' (expected A..G)");
    if (!pitch.child("octave")) doc_.fail(pitch, "<pitch> without <octave>");
    const long octave = doc_.integer(pitch.child("octave"), 0, 9, "<octave>");
    double alter = 0;
    if (const pugi::xml_node a = pitch.child("alter"))
      alter = doc_.decimal(a.child_value(), a, -9, 9, "<alter>");
    const auto own = transpose_.find(staff);
    const long value = (octave + 1) * 12 + semi + std::lround(std::trunc(alter)) +
                       (own != transpose_.end() ? own->second : transpose_all_);
    if (value < 0 || value > 127)
      doc_.fail(pitch, "pitch " + std::to_string(value) + " is outside MIDI 0..127");
    return static_cast<int>(value);
  }

  // <staff-tuning line="1"> is the lowest line = the lowest string = our string N; <capo> the
  // fret its frets are written from.
  void read_tuning(const pugi::xml_node& details, int staff) {
    if (const pugi::xml_node capo = details.child("capo"))
      staff_capo_[staff] = static_cast<int>(doc_.integer(capo, 0, kMaxFret, "<capo>"));
    if (!details.child("staff-tuning")) return;
    std::map<long, int> by_line;
    for (const pugi::xml_node& t : details.children("staff-tuning")) {
      const auto line = parse_int(t.attribute("line").value(), 1, kMaxStrings);
      if (!line)
        doc_.fail(t, "bad staff-tuning line '" + std::string(t.attribute("line").value()) + "'");
      const std::string step = t.child_value("tuning-step");
      const int semi = step.size() == 1 ? step_semitone(step[0]) : -1;
      if (semi < 0) doc_.fail(t, "bad <tuning-step> '" + step + "'");
      const pugi::xml_node octave = t.child("tuning-octave");
      if (!octave) doc_.fail(t, "<staff-tuning> without <tuning-octave>");
      const long oct = doc_.integer(octave, 0, 9, "<tuning-octave>");
      double alter = 0;
      if (const pugi::xml_node a = t.child("tuning-alter"))
        alter = doc_.decimal(a.child_value(), a, -2, 2, "<tuning-alter>");
      by_line[*line] = static_cast<int>((oct + 1) * 12 + semi + std::lround(alter));
    }
    long lines = by_line.rbegin()->first;
    if (const pugi::xml_node l = details.child("staff-lines"))
      lines = doc_.integer(l, 1, kMaxStrings, "<staff-lines>");
    std::vector<int> tuning;
    for (long line = lines; line >= 1; --line) {
      const auto it = by_line.find(line);
      if (it == by_line.end())
        doc_.fail(details, "no <staff-tuning> for line " + std::to_string(line));
      tuning.push_back(it->second);
    }
    staff_tuning_[staff] = tuning;
  }

  void read_direction(const pugi::xml_node& direction) {
    for (const pugi::xml_node& type : direction.children("direction-type")) {
      if (type.child("segno")) bar().marks |= BarMark::segno;
      if (type.child("coda")) bar().marks |= BarMark::coda;
    }
    read_jumps(direction.child("sound"));
    if (const pugi::xml_node sound = direction.child("sound"); sound.attribute("tempo")) {
      read_sound(sound);
      return;
    }
    // <metronome><beat-unit>quarter</beat-unit><beat-unit-dot/><per-minute>90</per-minute>
    for (const pugi::xml_node& type : direction.children("direction-type")) {
      const pugi::xml_node m = type.child("metronome");
      if (!m || !m.child("per-minute")) continue;
      double unit = type_quarters(m.child_value("beat-unit"));
      if (unit <= 0) continue;
      if (m.child("beat-unit-dot")) unit *= 1.5;
      const auto per_minute = parse_decimal(m.child_value("per-minute"), 1e-3, 1e5);
      if (!per_minute) continue; // text such as "c. 90" is a performance hint, not a tempo
      add_tempo(m, *per_minute * unit);
    }
  }

  void read_sound(const pugi::xml_node& sound) {
    read_jumps(sound);
    if (const pugi::xml_attribute t = sound.attribute("tempo"))
      add_tempo(sound, doc_.decimal(t.value(), sound, 0, 1e5, "tempo"));
  }

  void add_tempo(const pugi::xml_node& where, double bpm) {
    if (bpm < kMinBpm || bpm > kMaxBpm)
      doc_.fail(where, "tempo " + std::to_string(bpm) + " BPM out of range");
    tempo_.add(measure_start_ + cursor_, bpm);
    bar().tempos.push_back({cursor_, bpm});
  }

  // Length of a note from its <type> when <duration> is absent.
  double typed_quarters(const pugi::xml_node& note) const {
    double q = type_quarters(note.child_value("type"));
    if (q <= 0) doc_.fail(note, "note without <duration> or a known <type>");
    double dot = q;
    for (const pugi::xml_node& d : note.children("dot")) {
      (void)d;
      dot /= 2;
      q += dot;
    }
    if (const pugi::xml_node tm = note.child("time-modification")) {
      const long actual = doc_.integer(tm.child("actual-notes"), 1, 1000, "<actual-notes>");
      const long normal = doc_.integer(tm.child("normal-notes"), 1, 1000, "<normal-notes>");
      q = q * static_cast<double>(normal) / static_cast<double>(actual);
    }
    return q;
  }

  // Places the pending grace notes before the principal beat that starts at `principal`
  // (absolute quarters) in `voice`; returns how much later the principal beat starts.
  double place_graces(int voice, double principal) {
    if (grace_.beats.empty()) return 0;
    const double n = static_cast<double>(grace_.beats.size());
    const double each = n == 1 ? 1.0 / 8 : n == 2 ? 1.0 / 16 : 1.0 / 32;
    double at = grace_.before_beat ? principal - n * each : principal;
    for (const auto& beat : grace_.beats) {
      for (const std::size_t i : beat) {
        out_[i].start_q = at;
        out_[i].end_q = at + each;
      }
      at += each;
    }
    if (grace_.before_beat)
      for (const std::size_t i : last_beat_[voice]) out_[i].end_q -= n * each;
    const double shift = grace_.before_beat ? 0.0 : n * each;
    grace_ = GraceGroup{};
    return shift;
  }

  void read_note(const pugi::xml_node& n) {
    music_started_ = true;
    const pugi::xml_node grace_node = n.child("grace");
    const bool grace = static_cast<bool>(grace_node);
    const bool chord = static_cast<bool>(n.child("chord"));
    int voice = 0;
    if (const pugi::xml_node v = n.child("voice"))
      voice = static_cast<int>(parse_int(v.child_value(), 1, 1000).value_or(1)) - 1;
    double length = 0, start = cursor_;
    if (grace) {
      if (!chord || grace_.beats.empty()) {
        if (grace_.beats.empty())
          grace_.before_beat = std::strcmp(grace_node.attribute("slash").value(), "yes") == 0 ||
                               grace_node.attribute("make-time");
        grace_.beats.emplace_back();
      }
    } else {
      length = n.child("duration") ? duration_of(n) : typed_quarters(n);
      start = chord ? last_start_ : cursor_;
      if (!chord) {
        last_start_ = cursor_;
        cursor_ += length;
        beat_offset_ = place_graces(voice, measure_start_ + start);
        last_beat_[voice].clear();
      }
      start += beat_offset_;
      length = std::max(0.0, length - beat_offset_);
    }
    if (n.child("rest") || n.child("cue")) return;

    const pugi::xml_node notations = n.child("notations");
    const pugi::xml_node technical = notations.child("technical");
    const pugi::xml_node string_node = technical.child("string");
    const pugi::xml_node fret_node = technical.child("fret");
    int staff = 1;
    if (const pugi::xml_node s = n.child("staff"))
      staff = static_cast<int>(doc_.integer(s, 1, 64, "<staff>"));
    const auto tuning = staff_tuning_.find(staff);

    PendingNote p;
    Note& note = p.note;
    if (tuning != staff_tuning_.end()) {
      if (!string_node || !fret_node) return; // no tab position on a TAB staff (alphaTab: none)
      const int strings = static_cast<int>(tuning->second.size());
      note.string = static_cast<int>(doc_.integer(string_node, 1, strings, "<string>"));
      note.fret = static_cast<int>(doc_.integer(fret_node, 0, kMaxFret, "<fret>"));
    } else {
      // Beside a TAB staff a notation staff repeats the tab's notes (alphaTab ignores these too).
      if (!staff_tuning_.empty()) return;
      const pugi::xml_node pitch = n.child("pitch");
      if (!pitch) return; // <unpitched>: percussion
      note.string = 0;
      note.fret = 0;
      note.pitch = sounding_pitch(pitch, staff);
      p.pitch_only = pitched_ = true;
    }
    note.track = track_;
    note.voice = voice;
    note.bar = static_cast<int>(bar_);
    p.staff = staff;
    p.start_q = measure_start_ + start;
    p.end_q = p.start_q + length;
    read_techniques(n, notations, technical, note, grace);

    const auto key = std::make_tuple(note.string, note.fret, note.pitch, note.voice);
    bool tie_start = false, tie_stop = false;
    for (const pugi::xml_node& t : n.children("tie")) {
      tie_start |= std::strcmp(t.attribute("type").value(), "start") == 0;
      tie_stop |= std::strcmp(t.attribute("type").value(), "stop") == 0;
    }
    for (const pugi::xml_node& t : notations.children("tied")) {
      tie_start |= std::strcmp(t.attribute("type").value(), "start") == 0;
      tie_stop |= std::strcmp(t.attribute("type").value(), "stop") == 0;
    }
    if (grace) {
      grace_.beats.back().push_back(out_.size());
      out_.push_back(std::move(p));
      return;
    }
    if (tie_stop) {
      const auto open = open_ties_.find(key);
      if (open != open_ties_.end()) {
        PendingNote& origin = out_[open->second];
        origin.end_q = std::max(origin.end_q, p.end_q);
        origin.note.techniques |= Technique::tie_origin;
        last_beat_[voice].push_back(open->second);
        if (!tie_start) open_ties_.erase(open);
        return;
      }
    }
    if (tie_start) open_ties_[key] = out_.size();
    last_beat_[voice].push_back(out_.size());
    out_.push_back(std::move(p));
  }

  void read_techniques(const pugi::xml_node& n, const pugi::xml_node& notations,
                       const pugi::xml_node& technical, Note& note, bool grace) const {
    if (grace) note.techniques |= Technique::grace;
    if (std::strcmp(n.child_value("notehead"), "x") == 0) note.techniques |= Technique::dead_note;
    if (std::strcmp(technical.child("hammer-on").attribute("type").value(), "start") == 0)
      note.techniques |= Technique::hammer_on;
    if (std::strcmp(technical.child("pull-off").attribute("type").value(), "start") == 0)
      note.techniques |= Technique::pull_off;
    if (technical.child("harmonic")) note.techniques |= Technique::harmonic;
    if (const pugi::xml_node tap = technical.child("tap");
        tap && std::strcmp(tap.attribute("hand").value(), "left") != 0)
      note.techniques |= Technique::tapped;
    if (std::strcmp(notations.child("slide").attribute("type").value(), "start") == 0)
      note.techniques |= Technique::slide_legato;
    if (std::strcmp(notations.child("glissando").attribute("type").value(), "start") == 0)
      note.techniques |= Technique::slide_shift;
    if (notations.child("ornaments").child("wavy-line")) note.techniques |= Technique::vibrato;
    read_bend(technical, note);
    // Guitar fingering (MusicXML <fingering> guidance): 1 index .. 4 little, T or 0 thumb.
    for (const pugi::xml_node& f : technical.children("fingering")) {
      if (std::strcmp(f.attribute("alternate").value(), "yes") == 0) continue;
      const std::string text = ascii_lower(f.child_value());
      const auto finger = parse_int(text, 0, 4);
      if (finger)
        note.finger = static_cast<int>(*finger);
      else if (text == "t")
        note.finger = 0;
      break;
    }
    // Right hand: <pluck> p i m a c (t for the thumb, 1..5 thumb..little, as alphaTab reads
    // them); <up-bow>/<down-bow> are the picking strokes.
    if (const pugi::xml_node pluck = technical.child("pluck")) {
      const std::string text = ascii_lower(pluck.child_value());
      static const char* letters[] = {"p", "i", "m", "a", "c"};
      for (int i = 0; i < 5; ++i)
        if (text == letters[i] || text == std::to_string(i + 1)) note.right_finger = i;
      if (text == "t") note.right_finger = 0;
    }
    if (technical.child("down-bow")) note.pick_stroke = PickStroke::down;
    if (technical.child("up-bow")) note.pick_stroke = PickStroke::up;
  }

  // <bend><bend-alter>semitones</bend-alter>[<pre-bend/>|<release/>]</bend>, one element per
  // bend segment; segments share the note's duration evenly.
  void read_bend(const pugi::xml_node& technical, Note& note) const {
    std::vector<pugi::xml_node> bends;
    for (const pugi::xml_node& b : technical.children("bend")) bends.push_back(b);
    if (bends.empty()) return;
    note.techniques |= Technique::bend;
    std::size_t moving = 0;
    for (const pugi::xml_node& b : bends) moving += b.child("pre-bend") ? 0 : 1;
    double pitch = 0;
    note.bend.push_back(BendPoint{0, 0});
    std::size_t done = 0;
    for (const pugi::xml_node& b : bends) {
      const pugi::xml_node alter = b.child("bend-alter");
      if (!alter) doc_.fail(b, "<bend> without <bend-alter>");
      pitch += doc_.decimal(alter.child_value(), alter, -24, 24, "<bend-alter>");
      if (b.child("pre-bend")) {
        note.bend.back().semitones = pitch;
      } else {
        ++done;
        note.bend.push_back(
            BendPoint{static_cast<double>(done) / static_cast<double>(moving), pitch});
      }
    }
  }

  const Doc& doc_;
  const int track_;
  TempoMap& tempo_;
  std::vector<PendingNote>& out_;
  BarTable& table_;
  const MeasureList& measures_;
  std::size_t bar_ = 0;                             // index of the measure being read
  bool music_started_ = false;                      // a <note> was read in this measure
  std::vector<Simile> simile_all_;                  // per bar: the sign on all staves
  std::map<int, std::vector<Simile>> simile_staff_; // staff number → per bar: its own sign
  std::map<int, std::vector<int>> staff_tuning_;
  std::map<int, int> staff_capo_; // staff → the fret of its capo (<capo>)
  std::map<std::tuple<int, int, int, int>, std::size_t> open_ties_; // string, fret, pitch, voice
  std::map<int, int> transpose_; // staff → semitones its notes sound from the written pitch
  int transpose_all_ = 0;        // for the staves without their own
  bool pitched_ = false;         // pitch-only notes were read (and kept)
  double divisions_ = 1;
  int beats_ = 4, beat_type_ = 4;
  double measure_start_ = 0; // quarters
  double cursor_ = 0;        // quarters from the measure start
  double last_start_ = 0;    // start of the previous non-chord note (for <chord/>)
  double beat_offset_ = 0;   // on-beat grace time taken from the current beat
  struct GraceGroup {
    bool before_beat = false;
    std::vector<std::vector<std::size_t>> beats; // indices into out_, one list per grace beat
  } grace_;
  std::map<int, std::vector<std::size_t>> last_beat_; // voice → notes of its last beat
};

Score read_document(const Doc& doc, const ReadOptions& options) {
  const pugi::xml_node root = doc.root();
  const std::string kind = root.name();
  if (kind != "score-partwise" && kind != "score-timewise")
    doc.fail(root, "not a MusicXML score (root element <" + kind + ">)");

  // Parts in the order they are written; names from <part-list>.
  std::vector<std::string> ids;
  std::map<std::string, MeasureList> measures;
  if (kind == "score-partwise") {
    for (const pugi::xml_node& part : root.children("part")) {
      ids.push_back(part.attribute("id").value());
      for (const pugi::xml_node& m : part.children("measure"))
        measures[ids.back()].push_back({m, m});
    }
  } else {
    for (const pugi::xml_node& m : root.children("measure")) {
      for (const pugi::xml_node& part : m.children("part")) {
        const std::string id = part.attribute("id").value();
        if (!measures.count(id)) ids.push_back(id);
        measures[id].push_back({m, part});
      }
    }
  }
  std::map<std::string, std::string> names;
  for (const pugi::xml_node& sp : root.child("part-list").children("score-part"))
    names[sp.attribute("id").value()] = sp.child_value("part-name");

  Score score;
  TempoMap tempo(options.tempo_bpm > 0 ? options.tempo_bpm : 120.0);
  std::vector<PendingNote> pending;
  BarTable table;
  std::vector<PartReader> parts;
  parts.reserve(ids.size());
  for (std::size_t i = 0; i < ids.size(); ++i)
    parts.emplace_back(doc, static_cast<int>(i), tempo, pending, table, measures[ids[i]]);
  // In alphaTab's order, which the signs that run on across parts follow: part by part in a
  // partwise file, measure by measure in a timewise one.
  if (kind == "score-partwise") {
    for (PartReader& part : parts)
      while (part.read_next()) {
      }
  } else {
    for (bool more = true; more;) {
      more = false;
      for (PartReader& part : parts) more = part.read_next() || more;
    }
  }
  for (std::size_t i = 0; i < ids.size(); ++i) {
    parts[i].keep_tab_or_pitches();
    parts[i].expand_simile_bars();
    score.track_names.push_back(names.count(ids[i]) ? names[ids[i]] : ids[i]);
    score.track_tunings.push_back(parts[i].first_tuning());
    score.track_capos.push_back(parts[i].first_capo());
  }
  for (const std::vector<int>& t : score.track_tunings) {
    if (!t.empty()) {
      score.tuning = t;
      break;
    }
  }
  score.tempo_map = tempo.to_score();
  score.bars = std::move(table.bars);
  for (PendingNote& p : pending) {
    p.note.onset = tempo.seconds(p.start_q);
    p.note.duration = tempo.seconds(p.end_q) - p.note.onset;
    score.notes.push_back(std::move(p.note));
  }
  return score;
}

} // namespace

Score read_musicxml(const std::string& path, const Bytes& bytes, const ReadOptions& options) {
  const Doc doc(path, bytes);
  return read_document(doc, options);
}

// .mxl: META-INF/container.xml names the score in <rootfile full-path="...">; the first rootfile
// that is MusicXML (no media-type, or the MusicXML one) is read.
Score read_mxl(const std::string& path, const Bytes& bytes, const ReadOptions& options) {
  const std::string container_path = path + "/META-INF/container.xml";
  const Bytes container_bytes = zip_extract(bytes, "META-INF/container.xml", path);
  const Doc container(container_path, container_bytes);
  for (const pugi::xml_node& rf : container.root().child("rootfiles").children("rootfile")) {
    const std::string media = rf.attribute("media-type").value();
    if (!media.empty() && media != "application/vnd.recordare.musicxml+xml") continue;
    const std::string inner = rf.attribute("full-path").value();
    if (inner.empty()) container.fail(rf, "<rootfile> without full-path");
    const Bytes score_bytes = zip_extract(bytes, inner, path);
    return read_musicxml(path + "/" + inner, score_bytes, options);
  }
  container.fail(container.root(), "container.xml names no MusicXML rootfile");
}

} // namespace frethand::io
