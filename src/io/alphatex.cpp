// alphaTex reader (alphaTab's text format; syntax per CoderLine/alphaTabWebsite docs/alphatex).
// Reads tracks, staves (\tuning, default standard guitar), voices, bars, beats `fret.string`,
// chords `( ... )`, rests, sticky durations (`:8`, `.8`), dots, tuplets, `*N` multipliers,
// grace notes, ties (`{t}` or `-.s`), \ts, \tempo (bar and beat level), simile bars, repeats
// (\ro, \rc N), alternate endings (\ae N or \ae (N ...)), jumps and their targets (\jump Segno,
// \jump DaCapoAlFine, ...: the bar table of Score::bars), and the note marks the fretting hand
// cares about (lf fingering 1 = thumb .. 5 = little, h, slides, bends, vibrato, harmonics, dead
// notes, palm mute, let ring).
//
// Timing follows alphaTab's model, which is the format's reference implementation: 960 ticks
// per quarter, integer tick arithmetic for dots and tuplets, every bar as long as its time
// signature (beats of an overfull bar overlap the next), grace notes taking a 32nd (one),
// 64th (two) or 128th (three or more) from the beat before (or, `gr onbeat`, from their own
// beat), and a song that starts with grace notes shifted so that they start at 0.
#include "errors.hpp"
#include "formats.hpp"
#include "simile.hpp"
#include "text.hpp"
#include "timing.hpp"

#include <algorithm>
#include <cctype>
#include <cstring>
#include <map>
#include <optional>
#include <string_view>

namespace frethand::io {
namespace {

constexpr long kTicksPerQuarter = 960;
constexpr std::size_t kMaxBeats =
    2'000'000; // beats + notes after multipliers: far beyond any real file
constexpr long kMaxMultiplier = 10'000;
constexpr int kMaxStrings = 16;
constexpr int kMaxFret = 99;
constexpr int kMaxDepth = 64; // nesting of ( ) / { } in arguments

enum class Grace { none, before_beat, on_beat };

struct TexNote {
  int string = 0; // 1 = first string of \tuning (the highest)
  int fret = 0;
  bool tie = false;  // a tie destination: extends the note before it on this string
  bool hopo = false; // `h`: hammer-on or pull-off to the next note on this string
  Note note;         // finger and marks (string, fret, time filled in later)
};

struct TexBeat {
  std::vector<TexNote> notes;
  bool rest = false;
  long ticks = 0; // playback duration
  Grace grace = Grace::none;
  std::optional<double> tempo; // {tempo N}
  long start = 0;              // playback start within the bar (filled by time_voice)
};

struct TexBar {
  std::vector<TexBeat> beats;
  Simile simile = Simile::none;
  std::size_t simile_at = 0; // offset of its \simile tag, for errors
};

struct TexStaff {
  std::vector<int> tuning = {kStandardTuning.begin(), kStandardTuning.end()};
  int capo = 0; // \capo: the fret its frets are written from
  bool stringed = true;
  std::vector<std::vector<TexBar>> voices = {{}};
  int voice_tags = 0; // \voice tags seen in this staff
};

struct TexTrack {
  std::string name;
  std::vector<TexStaff> staves = {TexStaff{}};
};

struct MasterBar {
  int num = 4, den = 4;
  bool ts_set = false;
  bool repeat_start = false;
  int repeat_count = 0;
  std::uint32_t endings = 0;
  BarMark marks = BarMark::none;
  std::vector<std::pair<double, double>> tempos; // (ratio in the bar, bpm); ratio -1 = per beat
  long length() const { return static_cast<long>(num) * 4 * kTicksPerQuarter / den; }
};

// One token of argument lists: numbers keep their text so that "15.6" survives.
struct Value {
  enum Kind { number, string, ident, group } kind = ident;
  std::string text;
  double number_value = 0;
  std::vector<Value> items; // group
};

class Parser {
public:
  Parser(const std::string& path, std::string_view text) : path_(path), s_(text) {}

  [[noreturn]] void fail_at(std::size_t offset, const std::string& msg) const {
    const LineCol at = line_col(s_, offset);
    fail_at_line(path_, at.line, at.column, msg);
  }

  void parse() {
    while (true) {
      skip_space();
      if (at_end()) break;
      const char c = s_[pos_];
      if (c == '\\') {
        ++pos_;
        tag(identifier());
      } else if (c == '|') {
        ++pos_;
        end_bar();
      } else if (c == '.') {
        ++pos_; // alphaTex < 1.7 separates metadata . contents . sync points
      } else if (c == ':') {
        ++pos_;
        duration_ = duration_value();
        skip_space();
        if (peek('{')) {
          for (const auto& [name, args] : properties())
            if (name == "tu") sticky_tuplet_ = tuplet(args);
        }
      } else if (std::isdigit(static_cast<unsigned char>(c)) || c == '(' || c == '-' ||
                 std::isalpha(static_cast<unsigned char>(c))) {
        beat();
      } else {
        fail("unexpected '" + std::string(1, c) + "'");
      }
    }
  }

  std::vector<TexTrack> tracks;
  std::vector<MasterBar> master;

private:
  // ---- characters ----
  bool at_end() const { return pos_ >= s_.size(); }
  bool peek(char c) const { return pos_ < s_.size() && s_[pos_] == c; }
  [[noreturn]] void fail(const std::string& msg) const { fail_at(pos_, msg); }
  void skip_space() {
    while (pos_ < s_.size()) {
      const char c = s_[pos_];
      if (std::isspace(static_cast<unsigned char>(c))) {
        ++pos_;
      } else if (c == '/' && pos_ + 1 < s_.size() && s_[pos_ + 1] == '/') {
        while (pos_ < s_.size() && s_[pos_] != '\n') ++pos_;
      } else if (c == '/' && pos_ + 1 < s_.size() && s_[pos_ + 1] == '*') {
        const std::size_t end = s_.find("*/", pos_ + 2);
        if (end == std::string_view::npos) fail("unterminated /* comment");
        pos_ = end + 2;
      } else {
        break;
      }
    }
  }
  static bool ident_char(char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '#';
  }
  std::string identifier() {
    const std::size_t start = pos_;
    while (pos_ < s_.size() && ident_char(s_[pos_])) ++pos_;
    if (start == pos_) fail("expected a name");
    return ascii_lower(s_.substr(start, pos_ - start));
  }
  // An unsigned integer that is not the start of a name ("8va" is a name).
  std::optional<long> integer() {
    std::size_t end = pos_;
    while (end < s_.size() && std::isdigit(static_cast<unsigned char>(s_[end]))) ++end;
    if (end == pos_ || (end < s_.size() && std::isalpha(static_cast<unsigned char>(s_[end]))))
      return std::nullopt;
    const auto v = parse_int(s_.substr(pos_, end - pos_), 0, 1'000'000'000);
    if (!v) fail("number too large");
    pos_ = end;
    return v;
  }
  long expect_integer(const char* what) {
    const auto v = integer();
    if (!v) fail(std::string("expected ") + what);
    return *v;
  }

  // ---- argument values ----
  bool value_ahead() {
    skip_space();
    if (at_end()) return false;
    const char c = s_[pos_];
    return c == '"' || c == '\'' || c == '(' || std::isdigit(static_cast<unsigned char>(c)) ||
           ((c == '-' || c == '+') && pos_ + 1 < s_.size() &&
            std::isdigit(static_cast<unsigned char>(s_[pos_ + 1]))) ||
           ident_char(c);
  }
  Value value(int depth = 0) {
    if (depth > kMaxDepth) fail("arguments nested too deeply");
    skip_space();
    Value v;
    const char c = at_end() ? '\0' : s_[pos_];
    if (c == '"' || c == '\'') {
      v.kind = Value::string;
      const std::size_t start = pos_++;
      while (pos_ < s_.size() && s_[pos_] != c) pos_ += s_[pos_] == '\\' ? 2 : 1;
      if (pos_ >= s_.size()) fail_at(start, "unterminated string");
      v.text = std::string(s_.substr(start + 1, pos_ - start - 1));
      ++pos_;
    } else if (c == '(') {
      v.kind = Value::group;
      ++pos_;
      while (true) {
        skip_space();
        if (at_end()) fail("unterminated '('");
        if (peek(')')) break;
        v.items.push_back(value(depth + 1));
      }
      ++pos_;
    } else if (std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '+') {
      std::size_t end = pos_ + 1;
      while (end < s_.size() &&
             (std::isdigit(static_cast<unsigned char>(s_[end])) || s_[end] == '.'))
        ++end;
      if (end < s_.size() && std::isalpha(static_cast<unsigned char>(s_[end]))) {
        v.kind = Value::ident; // "8va", "15ma"
        v.text = identifier();
        return v;
      }
      v.kind = Value::number;
      v.text = std::string(s_.substr(pos_, end - pos_));
      const auto d = parse_decimal(v.text, -1e9, 1e9);
      if (!d) fail("bad number '" + v.text + "'");
      v.number_value = *d;
      pos_ = end;
    } else if (ident_char(c)) {
      v.kind = Value::ident;
      v.text = identifier();
    } else {
      fail("expected a value");
    }
    return v;
  }

  // A property list `{ name args name args ... }`. Which names take which arguments follows the
  // alphaTex reference (beat and note properties); a parenthesised group is always an argument.
  std::vector<std::pair<std::string, std::vector<Value>>> properties() {
    std::vector<std::pair<std::string, std::vector<Value>>> out;
    ++pos_; // '{'
    while (true) {
      skip_space();
      if (at_end()) fail("unterminated '{'");
      if (peek('}')) break;
      if (!ident_char(s_[pos_]) && s_[pos_] != '-') fail("expected a property name");
      std::string name = peek('-') ? (++pos_, std::string("-")) : identifier();
      out.push_back({name, property_args(name)});
    }
    ++pos_;
    return out;
  }

  std::vector<Value> property_args(const std::string& name) {
    // The plain (unparenthesised) values a property takes: how many, and which names count as
    // values (nullptr: none; "*": any name as the first value; else a list of words).
    struct Shape {
      const char* name;
      int max_values;
      const char* words;
    };
    static const Shape shapes[] = {{"tu", 2, nullptr},
                                   {"txt", 1, "*"},
                                   {"lyrics", 2, nullptr},
                                   {"tb", 16, "*"},
                                   {"tbe", 16, "*"},
                                   {"bu", 1, nullptr},
                                   {"bd", 1, nullptr},
                                   {"au", 1, nullptr},
                                   {"ad", 1, nullptr},
                                   {"ch", 1, "*"},
                                   {"dy", 1, "*"},
                                   {"tempo", 3, " hide "},
                                   {"volume", 1, nullptr},
                                   {"balance", 1, nullptr},
                                   {"tp", 2, " default buzzroll "},
                                   {"barre", 2, " full half "},
                                   {"rasg", 1, "*"},
                                   {"ot", 1, "*"},
                                   {"instrument", 1, "*"},
                                   {"bank", 1, nullptr},
                                   {"fermata", 2, "*"},
                                   {"beam", 1, "*"},
                                   {"ah", 1, nullptr},
                                   {"th", 1, nullptr},
                                   {"ph", 1, nullptr},
                                   {"sh", 1, nullptr},
                                   {"fh", 1, nullptr},
                                   {"tr", 2, nullptr},
                                   {"b", 16, "*"},
                                   {"be", 16, "*"},
                                   {"lf", 1, nullptr},
                                   {"rf", 1, nullptr},
                                   {"acc", 1, "*"},
                                   {"slur", 1, "*"},
                                   {"color", 1, "*"},
                                   {"label", 1, "*"},
                                   {"firstfret", 1, nullptr},
                                   {"showdiagram", 1, "*"},
                                   {"showfingering", 1, "*"},
                                   {"showname", 1, "*"},
                                   {"gr", 1, " onbeat beforebeat bendgrace ob bb bg "}};
    const Shape* shape = nullptr;
    for (const Shape& sh : shapes)
      if (name == sh.name) shape = &sh;
    skip_space();
    if (peek('(')) return value().items;
    // Unknown properties may still carry numbers or strings.
    const int max_values = shape ? shape->max_values : 16;
    const char* words = shape ? shape->words : nullptr;
    std::vector<Value> args;
    for (int i = 0; i < max_values && value_ahead() && !peek('('); ++i) {
      const char c = s_[pos_];
      const bool is_name = !(c == '"' || c == '\'' || c == '-' || c == '+' ||
                             std::isdigit(static_cast<unsigned char>(c)));
      if (is_name) {
        std::size_t end = pos_;
        while (end < s_.size() && ident_char(s_[end])) ++end;
        const std::string word = " " + ascii_lower(s_.substr(pos_, end - pos_)) + " ";
        const bool any = words && std::strcmp(words, "*") == 0 && i == 0;
        if (!any && !(words && std::strstr(words, word.c_str()))) break;
      }
      args.push_back(value());
    }
    return args;
  }

  // ---- structure ----
  TexTrack& track() {
    if (tracks.empty()) tracks.emplace_back();
    return tracks.back();
  }
  TexStaff& staff() { return track().staves.back(); }
  std::vector<TexBar>& voice() { return staff().voices[voice_]; }
  TexBar& bar() {
    if (bar_ >= 100'000) fail("more than 100000 bars");
    while (voice().size() <= bar_) voice().emplace_back();
    if (master.size() <= bar_) master.resize(bar_ + 1);
    return voice()[bar_];
  }
  bool staff_has_content(const TexStaff& st) const {
    for (const auto& v : st.voices)
      for (const TexBar& b : v)
        if (!b.beats.empty()) return true;
    return false;
  }
  void end_bar() {
    bar();
    ++bar_;
  }

  void tag(const std::string& name) {
    const std::size_t at = pos_;
    if (name == "track") {
      if (!tracks.empty() && (track().staves.size() > 1 || staff_has_content(staff())))
        tracks.emplace_back();
      TexTrack& t = track();
      std::vector<Value> args = tag_args(2, false);
      if (!args.empty() && args[0].kind != Value::number) t.name = args[0].text;
      skip_block();
      voice_ = 0;
      bar_ = 0;
    } else if (name == "staff") {
      if (staff_has_content(staff())) track().staves.emplace_back();
      skip_block();
      voice_ = 0;
      bar_ = 0;
    } else if (name == "voice") {
      // As alphaTab reads it: the first \voice of a staff names the voice already being written;
      // each later one starts a new voice from the staff's first bar.
      if (staff().voice_tags++ > 0) {
        staff().voices.emplace_back();
        voice_ = staff().voices.size() - 1;
        bar_ = 0;
      }
    } else if (name == "tuning") {
      tuning(at);
    } else if (name == "capo") {
      const std::vector<Value> args = tag_args(1, true);
      const auto fret = args.size() == 1 && args[0].kind == Value::number
                            ? parse_int(args[0].text, 0, 36)
                            : std::nullopt;
      if (!fret) fail_at(at, "\\capo expects the fret it sits at, 0..36");
      staff().capo = *fret;
    } else if (name == "instrument") {
      const std::vector<Value> args = tag_args(1, true);
      if (!args.empty() && ascii_lower(args[0].text) == "percussion") staff().stringed = false;
    } else if (name == "ts") {
      const std::vector<Value> args = tag_args(2, true);
      MasterBar& m = (bar(), master[bar_]);
      if (args.size() == 2 && args[0].kind == Value::number && args[1].kind == Value::number) {
        const auto n = parse_int(args[0].text, 1, 128), d = parse_int(args[1].text, 1, 128);
        if (!n || !d || (*d & (*d - 1)) != 0) fail_at(at, "bad time signature");
        m.num = static_cast<int>(*n);
        m.den = static_cast<int>(*d);
      } else if (args.size() == 1 && args[0].text == "common") {
        m.num = m.den = 4;
      } else {
        fail_at(at, "\\ts expects two numbers");
      }
      m.ts_set = true; // bars after it without their own \ts inherit it (build_score)
    } else if (name == "tempo") {
      const std::vector<Value> args = tag_args(3, true);
      if (args.empty() || args[0].kind != Value::number) fail_at(at, "\\tempo expects a number");
      bar();
      master[bar_].tempos.push_back({0.0, bpm(args[0], at)});
    } else if (name == "ro") {
      bar();
      master[bar_].repeat_start = true;
    } else if (name == "rc") {
      const std::vector<Value> args = tag_args(1, false);
      const auto count = args.empty() || args[0].kind != Value::number
                             ? std::nullopt
                             : parse_int(args[0].text, 0, 1'000'000);
      if (!count) fail_at(at, "\\rc expects the number of times the section is played");
      bar();
      master[bar_].repeat_count = static_cast<int>(*count);
    } else if (name == "ae") {
      const std::vector<Value> args = tag_args(8, false);
      if (args.empty()) fail_at(at, "\\ae expects the passes of the ending, such as \\ae (1 2)");
      bar();
      for (const Value& v : args) {
        const auto pass = v.kind == Value::number ? parse_int(v.text, 1, 31) : std::nullopt;
        if (!pass) fail_at(at, "bad alternate ending '" + v.text + "' (expected 1..31)");
        master[bar_].endings |= 1u << (*pass - 1);
      }
    } else if (name == "jump") {
      const std::vector<Value> args = tag_args(1, true);
      const std::string word = args.empty() ? "" : ascii_lower(args[0].text);
      const BarMark mark = jump_mark(word);
      if (mark == BarMark::none)
        fail_at(at, "unknown \\jump '" + (args.empty() ? std::string() : args[0].text) +
                        "' (Segno, Coda, Fine, DaCapo, DalSegnoAlCoda, DaCoda, ...)");
      bar();
      master[bar_].marks |= mark;
    } else if (name == "simile") {
      const std::vector<Value> args = tag_args(1, true);
      const std::string mark = args.empty() ? "" : ascii_lower(args[0].text);
      bar().simile_at = at;
      bar().simile = mark == "simple"           ? Simile::simple
                     : mark == "firstofdouble"  ? Simile::first_of_double
                     : mark == "secondofdouble" ? Simile::second_of_double
                                                : Simile::none;
    } else {
      // Other metadata (titles, layout, key, clef, chords, sync points...) does not change
      // which notes sound when: its arguments are read and dropped.
      tag_args(64, true);
      skip_block();
    }
  }

  // alphaTab's names of the \jump directions, in BarMark's (its Direction's) order.
  static BarMark jump_mark(const std::string& word) {
    static const char* const names[kBarMarkCount] = {"fine",
                                                     "segno",
                                                     "segnosegno",
                                                     "coda",
                                                     "doublecoda",
                                                     "dacapo",
                                                     "dacapoalcoda",
                                                     "dacapoaldoublecoda",
                                                     "dacapoalfine",
                                                     "dalsegno",
                                                     "dalsegnoalcoda",
                                                     "dalsegnoaldoublecoda",
                                                     "dalsegnoalfine",
                                                     "dalsegnosegno",
                                                     "dalsegnosegnoalcoda",
                                                     "dalsegnosegnoaldoublecoda",
                                                     "dalsegnosegnoalfine",
                                                     "dacoda",
                                                     "dadoublecoda"};
    for (int i = 0; i < kBarMarkCount; ++i)
      if (word == names[i]) return static_cast<BarMark>(1u << i);
    return BarMark::none;
  }

  // Arguments of a metadata tag: one parenthesised group, or up to `max` plain values (numbers
  // and strings; names only when `names`; never the start of a beat such as "3.3" or "r").
  std::vector<Value> tag_args(int max, bool names) {
    skip_space();
    if (peek('(')) return value().items;
    std::vector<Value> args;
    for (int i = 0; i < max && value_ahead() && !peek('('); ++i) {
      const char c = s_[pos_];
      if (std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '+') {
        // "3.3" after a tag is a beat, not an argument.
        std::size_t end = pos_ + 1;
        while (end < s_.size() && std::isdigit(static_cast<unsigned char>(s_[end]))) ++end;
        if (end < s_.size() && s_[end] == '.' && end + 1 < s_.size() &&
            std::isdigit(static_cast<unsigned char>(s_[end + 1])))
          break;
      } else if (c != '"' && c != '\'') {
        if (!names) break;
        // Names: not a rest, dead note or beat ("r", "x.3"), and not a pitch beat ("C4.4").
        std::size_t end = pos_;
        while (end < s_.size() && ident_char(s_[end])) ++end;
        if (end < s_.size() && s_[end] == '.') break;
        const std::string word = ascii_lower(s_.substr(pos_, end - pos_));
        if (word == "r" || word == "rest") break;
      }
      args.push_back(value());
    }
    return args;
  }
  void skip_block() {
    skip_space();
    if (peek('{')) properties();
  }

  double bpm(const Value& v, std::size_t at) const {
    if (v.number_value < kMinBpm || v.number_value > kMaxBpm) fail_at(at, "tempo out of range");
    return v.number_value;
  }

  // \tuning (E4 B3 G3 D3 A2 E2) | \tuning E4 B3 ... | \tuning piano/none/voice: string 1 first.
  void tuning(std::size_t at) {
    skip_space();
    std::vector<Value> args;
    if (peek('(')) {
      args = value().items;
    } else {
      while (value_ahead() && ident_char(s_[pos_]) &&
             !std::isdigit(static_cast<unsigned char>(s_[pos_]))) {
        std::size_t end = pos_;
        while (end < s_.size() && ident_char(s_[end])) ++end;
        if (end < s_.size() && s_[end] == '.') break; // a pitch beat ("C4.4")
        args.push_back(value());
      }
    }
    skip_block();
    if (args.size() == 1 &&
        (args[0].text == "piano" || args[0].text == "none" || args[0].text == "voice")) {
      staff().stringed = false;
      staff().tuning.clear();
      return;
    }
    if (args.empty() || args.size() > static_cast<std::size_t>(kMaxStrings))
      fail_at(at, "\\tuning expects 1 to 16 notes such as E4");
    std::vector<int> t;
    for (const Value& v : args) {
      const int midi = midi_from_pitch_name(v.text);
      if (midi < 0) fail_at(at, "bad tuning note '" + v.text + "'");
      t.push_back(midi);
    }
    staff().tuning = t;
    staff().stringed = true;
  }
  // ---- beats ----
  long duration_value() {
    skip_space();
    bool negative = false;
    if (peek('-')) negative = (++pos_, true);
    const long v = expect_integer("a duration (1, 2, 4, 8, 16, 32, 64, 128 or 256)");
    if (negative && (v == 2 || v == 4)) return -v;
    if (negative || v < 1 || v > 256 || (v & (v - 1)) != 0)
      fail("bad duration " + std::to_string(v) + " (expected 1, 2, 4, ... 256)");
    return v;
  }
  static long duration_ticks(long value) {
    return value < 0 ? 4 * kTicksPerQuarter * -value : 4 * kTicksPerQuarter / value;
  }
  std::pair<long, long> tuplet(const std::vector<Value>& args) const {
    if (args.size() == 2)
      return {std::max(1L, static_cast<long>(args[0].number_value)),
              std::max(1L, static_cast<long>(args[1].number_value))};
    const long n = args.empty() ? 0 : static_cast<long>(args[0].number_value);
    switch (n) {
    case 3: return {3, 2};
    case 5:
    case 6:
    case 7: return {n, 4};
    case 9:
    case 10:
    case 11:
    case 12: return {n, 8};
    default: fail("bad tuplet (expected 3, 5, 6, 7, 9, 10, 11, 12 or two numbers)");
    }
  }

  void beat() {
    const std::size_t at = pos_;
    TexBeat b;
    if (peek('(')) {
      ++pos_;
      while (true) {
        skip_space();
        if (at_end()) fail("unterminated chord '('");
        if (peek(')')) break;
        note(b);
      }
      ++pos_;
    } else if (std::isalpha(static_cast<unsigned char>(s_[pos_])) && word_ahead("r")) {
      pos_ += 1;
      b.rest = true;
    } else if (word_ahead("rest")) {
      pos_ += 4;
      b.rest = true;
    } else {
      note(b);
    }
    skip_space();
    if (peek('.')) {
      ++pos_;
      duration_ = duration_value();
    }
    int dots = 0;
    std::pair<long, long> tu = sticky_tuplet_;
    skip_space();
    // Beat properties may also stand in a single note's braces ("3.3{tu 3}"): both lists count.
    std::vector<std::pair<std::string, std::vector<Value>>> props = std::move(pending_beat_props_);
    pending_beat_props_.clear();
    if (peek('{')) {
      for (auto& p : properties()) props.push_back(std::move(p));
    }
    {
      PickStroke stroke = PickStroke::none;
      bool picked = false; // a pick stroke written, which a brush does not override
      for (const auto& [name, args] : props) {
        if (name == "d")
          dots = 1;
        else if (name == "dd")
          dots = 2;
        else if (name == "tu")
          tu = tuplet(args);
        else if (name == "gr") {
          const std::string kind = args.empty() ? "" : args[0].text;
          b.grace = (kind == "onbeat" || kind == "ob") ? Grace::on_beat : Grace::before_beat;
        } else if (name == "tempo" && !args.empty() && args[0].kind == Value::number) {
          b.tempo = bpm(args[0], at);
        } else if (name == "su" || name == "sd" || name == "bu" || name == "bd") {
          // Pick strokes up and down; a brush (strum) up or down where no pick stroke is written.
          const bool pick = name[0] == 's';
          if (pick || !picked) stroke = name[1] == 'u' ? PickStroke::up : PickStroke::down;
          picked = picked || pick;
        }
      }
      for (TexNote& n : b.notes) n.note.pick_stroke = stroke;
    }
    long ticks = duration_ticks(duration_);
    if (dots == 1) ticks += ticks / 2;
    if (dots == 2) ticks += (ticks / 4) * 3;
    if (tu.first > 0) ticks = ticks * tu.second / tu.first;
    b.ticks = ticks;
    long repeat = 1;
    skip_space();
    if (peek('*')) {
      ++pos_;
      skip_space();
      repeat = expect_integer("a repeat count after '*'");
      if (repeat < 1 || repeat > kMaxMultiplier) fail_at(at, "beat repeat count out of range");
    }
    TexBar& target = bar();
    for (long i = 0; i < repeat; ++i) {
      // Beats and notes after multipliers are bounded, so a small file cannot demand gigabytes.
      beat_count_ += 1 + b.notes.size();
      if (beat_count_ > kMaxBeats) fail_at(at, "too many beats and notes");
      target.beats.push_back(b);
    }
  }
  bool word_ahead(const char* word) const {
    const std::size_t n = std::strlen(word);
    if (s_.size() < pos_ + n) return false;
    if (ascii_lower(s_.substr(pos_, n)) != word) return false;
    return pos_ + n == s_.size() || !ident_char(s_[pos_ + n]);
  }

  // fret.string{props} | x.string | -.string (tie) | a pitch such as C4 (no tab position).
  void note(TexBeat& b) {
    skip_space();
    const std::size_t at = pos_;
    TexNote n;
    bool pitched = false;
    if (peek('x') || peek('X')) {
      ++pos_;
      n.note.techniques |= Technique::dead_note;
    } else if (peek('-')) {
      ++pos_;
      n.tie = true;
    } else if (const auto fret = integer()) {
      if (*fret > kMaxFret) fail_at(at, "fret " + std::to_string(*fret) + " out of range");
      n.fret = static_cast<int>(*fret);
    } else if (std::isalpha(static_cast<unsigned char>(s_[pos_]))) {
      identifier(); // C4, a percussion name: not a fretted note
      pitched = true;
    } else {
      fail("expected a note (fret.string)");
    }
    if (!pitched) {
      if (!peek('.')) fail("expected '.string' after the fret");
      ++pos_;
      const long string = expect_integer("a string number");
      if (string < 1 || string > kMaxStrings)
        fail_at(at, "string " + std::to_string(string) + " out of range");
      n.string = static_cast<int>(string);
      if (staff().stringed && n.string > static_cast<int>(staff().tuning.size()))
        fail_at(at, "string " + std::to_string(string) + " but the staff has " +
                        std::to_string(staff().tuning.size()) + " strings");
    }
    skip_space();
    if (peek('{')) {
      for (auto& [name, args] : properties()) {
        if (name == "d" || name == "dd" || name == "tu" || name == "gr" || name == "tempo" ||
            name == "su" || name == "sd" || name == "bu" || name == "bd")
          pending_beat_props_.push_back({std::move(name), std::move(args)});
        else
          note_property(n, name, args);
      }
    }
    if (!pitched) b.notes.push_back(std::move(n));
  }

  void note_property(TexNote& n, const std::string& name, const std::vector<Value>& args) const {
    Note& note = n.note;
    if (name == "t" || name == "-")
      n.tie = true;
    else if (name == "h")
      n.hopo = true;
    else if (name == "x")
      note.techniques |= Technique::dead_note;
    else if (name == "sl")
      note.techniques |= Technique::slide_legato;
    else if (name == "ss")
      note.techniques |= Technique::slide_shift;
    else if (name == "sib")
      note.techniques |= Technique::slide_in_below;
    else if (name == "sia")
      note.techniques |= Technique::slide_in_above;
    else if (name == "sod" || name == "psd")
      note.techniques |= Technique::slide_out_down;
    else if (name == "sou" || name == "psu")
      note.techniques |= Technique::slide_out_up;
    else if (name == "v" || name == "vw")
      note.techniques |= Technique::vibrato;
    else if (name == "nh" || name == "ah" || name == "th" || name == "ph" || name == "sh" ||
             name == "fh")
      note.techniques |= Technique::harmonic;
    else if (name == "lr")
      note.techniques |= Technique::let_ring;
    else if (name == "pm")
      note.techniques |= Technique::palm_mute;
    else if (name == "lht")
      note.techniques |= Technique::tapped;
    else if (name == "b" || name == "be")
      bend(note, name == "be", args);
    else if ((name == "lf" || name == "rf") && !args.empty()) {
      // alphaTex fingers: 1 thumb (p), 2 index (i), 3 middle (m), 4 ring (a), 5 little (c) → ours
      // 0..4.
      const long f = static_cast<long>(args[0].number_value);
      if (f >= 1 && f <= 5)
        (name == "lf" ? note.finger : note.right_finger) = static_cast<int>(f - 1);
    }
  }

  // `be (type pos value pos value ...)`: positions 0..60, values in quarter tones;
  // `b (value value ...)`: values spread evenly over the note.
  static void bend(Note& note, bool with_positions, const std::vector<Value>& args) {
    std::vector<double> numbers;
    for (const Value& v : args)
      if (v.kind == Value::number) numbers.push_back(v.number_value);
    note.bend.clear();
    if (with_positions) {
      for (std::size_t i = 0; i + 1 < numbers.size(); i += 2)
        note.bend.push_back({std::clamp(numbers[i] / 60.0, 0.0, 1.0), numbers[i + 1] / 2.0});
    } else {
      for (std::size_t i = 0; i < numbers.size(); ++i)
        note.bend.push_back({numbers.size() > 1
                                 ? static_cast<double>(i) / static_cast<double>(numbers.size() - 1)
                                 : 0.0,
                             numbers[i] / 2.0});
    }
    if (!note.bend.empty()) note.techniques |= Technique::bend;
  }

  const std::string& path_;
  std::string_view s_;
  std::size_t pos_ = 0;
  std::size_t voice_ = 0;
  std::size_t bar_ = 0;
  long duration_ = 4;
  std::pair<long, long> sticky_tuplet_ = {0, 0};
  std::size_t beat_count_ = 0;
  std::vector<std::pair<std::string, std::vector<Value>>> pending_beat_props_;
};

// Playback starts and durations of one voice, bar by bar (grace notes steal time; see top).
void time_voice(std::vector<TexBar>& bars) {
  TexBeat* last_of_previous_bar = nullptr;
  for (TexBar& bar : bars) {
    long cur = 0;
    std::size_t group = SIZE_MAX; // first beat of the current run of grace beats
    for (std::size_t i = 0; i < bar.beats.size(); ++i) {
      TexBeat& b = bar.beats[i];
      if (b.grace != Grace::none) {
        if (group == SIZE_MAX) group = i;
        b.start = cur;
        continue;
      }
      if (group != SIZE_MAX) {
        // One grace note plays a 32nd, two a 64th each, three or more a 128th each.
        const long graces = static_cast<long>(i - group);
        const long each = graces == 1   ? kTicksPerQuarter / 8
                          : graces == 2 ? kTicksPerQuarter / 16
                                        : kTicksPerQuarter / 32;
        long at = bar.beats[group].start;
        if (bar.beats[group].grace == Grace::before_beat) {
          // Taken from the end of the beat before (possibly the last beat of the bar before).
          TexBeat* before = group > 0 ? &bar.beats[group - 1] : last_of_previous_bar;
          at = -each * graces;
          if (before) {
            before->ticks -= each * graces;
            if (group > 0) at = before->start + before->ticks;
          }
        } else {
          b.ticks -= each * graces; // on the beat: taken from the beat itself
        }
        for (std::size_t g = group; g < i; ++g, at += each) {
          bar.beats[g].start = at;
          bar.beats[g].ticks = each;
        }
        cur = at;
        group = SIZE_MAX;
      }
      b.start = cur;
      cur += b.ticks;
    }
    if (!bar.beats.empty()) last_of_previous_bar = &bar.beats.back();
  }
}

// The simile mark of a staff's bar (set in any of its voices).
Simile simile_of(const TexStaff& st, std::size_t bar) {
  Simile mark = Simile::none;
  for (const auto& v : st.voices)
    if (bar < v.size()) mark = std::max(mark, v[bar].simile);
  return mark;
}

Score build_score(Parser& p, const ReadOptions& options) {
  Score score;
  if (p.tracks.empty()) p.tracks.emplace_back();
  // A time signature holds until the next one.
  for (std::size_t i = 1; i < p.master.size(); ++i) {
    if (!p.master[i].ts_set) {
      p.master[i].num = p.master[i - 1].num;
      p.master[i].den = p.master[i - 1].den;
    }
  }
  std::vector<long> bar_start(p.master.size() + 1, 0);
  for (std::size_t i = 0; i < p.master.size(); ++i)
    bar_start[i + 1] = bar_start[i] + p.master[i].length();

  for (TexTrack& t : p.tracks)
    for (TexStaff& st : t.staves)
      for (auto& v : st.voices) time_voice(v);

  // A song that starts with grace notes is shifted so that they start at 0 (alphaTab's player).
  long shift = 0;
  for (const TexTrack& t : p.tracks)
    for (const TexStaff& st : t.staves)
      for (const auto& v : st.voices)
        if (!v.empty() && !v[0].beats.empty()) shift = std::max(shift, -v[0].beats[0].start);

  // Tempo changes: bar tempos at their bar's start, beat tempos where the beat starts.
  std::vector<std::pair<long, double>> tempo_ticks;
  for (std::size_t i = 0; i < p.master.size(); ++i)
    for (const auto& [ratio, bpm] : p.master[i].tempos)
      tempo_ticks.push_back(
          {bar_start[i] + static_cast<long>(ratio * static_cast<double>(p.master[i].length())),
           bpm});
  for (const TexTrack& t : p.tracks)
    for (const TexStaff& st : t.staves)
      for (const auto& v : st.voices)
        for (std::size_t i = 0; i < v.size() && i < p.master.size(); ++i)
          for (const TexBeat& b : v[i].beats)
            if (b.tempo) tempo_ticks.push_back({bar_start[i] + b.start, *b.tempo});
  std::stable_sort(tempo_ticks.begin(), tempo_ticks.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  double first_bpm = options.tempo_bpm > 0 ? options.tempo_bpm : 120.0;
  if (!tempo_ticks.empty() && tempo_ticks.front().first == 0)
    first_bpm = tempo_ticks.front().second;
  TempoMap tempo(first_bpm);
  for (const auto& [tick, bpm] : tempo_ticks)
    tempo.add(static_cast<double>(tick + shift) / kTicksPerQuarter, bpm);
  const auto seconds = [&](long tick) {
    return tempo.seconds(static_cast<double>(tick + shift) / kTicksPerQuarter);
  };

  // The bar table: where each bar starts on the tempo map's axis, its marks and its tempos.
  for (std::size_t i = 0; i < p.master.size(); ++i) {
    const MasterBar& m = p.master[i];
    Bar b;
    b.quarter_position = static_cast<double>(bar_start[i] + shift) / kTicksPerQuarter;
    b.quarters = static_cast<double>(m.length()) / kTicksPerQuarter;
    b.repeat_start = m.repeat_start;
    b.repeat_count = m.repeat_count;
    b.endings = m.endings;
    b.marks = m.marks;
    score.bars.push_back(std::move(b));
  }
  for (const auto& [tick, bpm] : tempo_ticks) {
    // The bar a tempo mark stands in: the last one starting at or before it.
    const auto after = std::upper_bound(bar_start.begin(), bar_start.end() - 1, tick);
    const std::size_t i =
        after == bar_start.begin() ? 0 : static_cast<std::size_t>(after - bar_start.begin()) - 1;
    if (i < score.bars.size())
      score.bars[i].tempos.push_back(
          {static_cast<double>(tick - bar_start[i]) / kTicksPerQuarter, bpm});
  }

  for (std::size_t ti = 0; ti < p.tracks.size(); ++ti) {
    TexTrack& t = p.tracks[ti];
    score.track_names.push_back(t.name.empty() ? "Track " + std::to_string(ti + 1) : t.name);
    score.track_tunings.push_back(t.staves[0].stringed ? t.staves[0].tuning : std::vector<int>{});
    score.track_capos.push_back(t.staves[0].stringed ? t.staves[0].capo : 0);
    for (std::size_t si = 0; si < t.staves.size(); ++si) {
      TexStaff& st = t.staves[si];
      if (!st.stringed || st.tuning.empty()) continue;
      // A simile bar sounds the bar it points to (all voices of the staff).
      const std::vector<std::size_t> sources =
          simile_sources(p.master.size(), [&](std::size_t i) { return simile_of(st, i); });
      for (std::size_t vi = 0; vi < st.voices.size(); ++vi) {
        auto& bars = st.voices[vi];
        std::map<int, std::size_t> last_on_string; // string → index in score.notes
        std::map<int, std::size_t> hopo_from;      // string → origin of an `h`
        for (std::size_t bi = 0; bi < p.master.size(); ++bi) {
          const std::size_t source = sources[bi];
          if (source >= bars.size()) continue;
          for (const TexBeat& b : bars[source].beats) {
            if (b.rest) continue;
            const long start = bar_start[bi] + b.start, end = start + b.ticks;
            for (const TexNote& n : b.notes) {
              if (n.tie) {
                const auto origin = last_on_string.find(n.string);
                if (origin != last_on_string.end()) {
                  Note& o = score.notes[origin->second];
                  o.duration = seconds(end) - o.onset;
                  o.techniques |= Technique::tie_origin;
                  continue;
                }
              }
              Note note = n.note;
              note.string = n.string;
              note.fret = n.fret;
              note.track = static_cast<int>(ti);
              note.voice = static_cast<int>(vi);
              note.onset = seconds(start);
              note.duration = seconds(end) - note.onset;
              note.bar = static_cast<int>(bi);
              if (b.grace != Grace::none) note.techniques |= Technique::grace;
              if (const auto h = hopo_from.find(n.string); h != hopo_from.end()) {
                Note& o = score.notes[h->second];
                o.techniques |= note.fret < o.fret ? Technique::pull_off : Technique::hammer_on;
                hopo_from.erase(h);
              }
              if (n.hopo) hopo_from[n.string] = score.notes.size();
              last_on_string[n.string] = score.notes.size();
              score.notes.push_back(std::move(note));
              if (score.notes.size() > kMaxScoreNotes)
                p.fail_at(bi < bars.size() ? bars[bi].simile_at : 0,
                          "more than " + std::to_string(kMaxScoreNotes) +
                              " notes (simile bars repeat too much)");
            }
          }
        }
        for (const auto& [string, index] : hopo_from)
          score.notes[index].techniques |= Technique::hammer_on;
      }
    }
  }
  for (const auto& tuning : score.track_tunings) {
    if (!tuning.empty()) {
      score.tuning = tuning;
      break;
    }
  }
  score.tempo_map = tempo.to_score();
  return score;
}

} // namespace

Score read_alphatex(const std::string& path, const Bytes& bytes, const ReadOptions& options) {
  std::string_view text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  if (text.size() >= 3 && text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  Parser p(path, text);
  p.parse();
  return build_score(p, options);
}

} // namespace frethand::io
