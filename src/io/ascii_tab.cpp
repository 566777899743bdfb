// ASCII tab reader. No standard exists, only conventions shared by tab sites; this reader
// accepts the common ones and states its one timing rule plainly (docs/ascii_tab.md):
//
//   TIMING RULE: every character column of a staff block is one sixteenth note at the tempo
//   (--tempo, else a "Tempo: N" / "N bpm" text line, else 120 BPM), except bar-line columns
//   (a '|' on any string), which take no time. A note starts at the column of its first digit
//   and lasts until the next column where any string starts a note, or the end of its block.
//   Blocks follow each other without gaps; a block marked "x3" sounds three times: each block is
//   one bar of Score::bars, "x3" a repeat of it that played_order() unrolls.
//
// Staff blocks: 4..12 consecutive lines, highest string on top, each with an optional label
// ("e|", "Eb|", "D-", "|") then tab characters. Frets are one or two digits. Between notes on a
// line: h hammer-on, p pull-off, / \ slides (and slide in/out next to a dash), b bend (7b9, the
// target is not a new note), r release (7b9r7), ~ vibrato, x dead note, (7) ghost note (read as
// a note), <7> natural harmonic. Tuning: the labels, or a "Tuning: D A D G B E" line (low to
// high), else standard tuning for the string count. A "Capo: 3" line: frets count from the capo
// (Score::track_capos). Other text between blocks is ignored.
#include "errors.hpp"
#include "formats.hpp"
#include "text.hpp"
#include "timing.hpp"

#include <algorithm>
#include <cctype>
#include <cstring>
#include <optional>
#include <string_view>

namespace frethand::io {
namespace {

constexpr std::size_t kMinStrings = 4, kMaxStrings = 12;
constexpr std::size_t kMaxRepeat = 64;
constexpr std::size_t kMaxNotes = 1'000'000; // after repeats: bounds memory for hostile files
constexpr double kDefaultBpm = 120;
constexpr int kMaxCapo = 36; // as the Guitar Pro readers accept

struct Line {
  std::size_t number = 0; // 1-based
  std::string_view text;
};

std::vector<Line> split_lines(std::string_view all) {
  std::vector<Line> lines;
  std::size_t start = 0, number = 1;
  while (start <= all.size()) {
    std::size_t end = all.find('\n', start);
    if (end == std::string_view::npos) end = all.size();
    std::string_view text = all.substr(start, end - start);
    if (!text.empty() && text.back() == '\r') text.remove_suffix(1);
    lines.push_back({number++, text});
    start = end + 1;
  }
  return lines;
}

// Pitch class of a note name ("E", "eb", "F#"), or -1.
int pitch_class(std::string_view name) {
  static const int base[] = {9, 11, 0, 2, 4, 5, 7}; // A B C D E F G
  if (name.empty()) return -1;
  const char c = static_cast<char>(std::toupper(static_cast<unsigned char>(name[0])));
  if (c < 'A' || c > 'G') return -1;
  int pc = base[c - 'A'];
  if (name.size() == 2 && name[1] == '#')
    pc += 1;
  else if (name.size() == 2 && name[1] == 'b')
    pc += 11;
  else if (name.size() != 1)
    return -1;
  return pc % 12;
}

bool is_tab_char(char c) {
  return std::isdigit(static_cast<unsigned char>(c)) ||
         (c != 0 && std::strchr("-|hpbr/\\~xX()<>*.sv=: ", c));
}

struct TabLine {
  std::size_t number = 0;
  std::string label;       // note name, "" when absent
  std::string_view body;   // after the label and its separator
  std::size_t body_column; // 1-based column of body[0] in the line
  std::optional<long> repeat;
};

// "x3", "(x3)", "[x3]", "x 3" (the whole of `s` after trimming), or nullopt.
std::optional<long> repeat_count(std::string_view s) {
  std::string t;
  for (char c : s)
    if (!std::isspace(static_cast<unsigned char>(c))) t += static_cast<char>(std::tolower(c));
  if (t.rfind("repeat", 0) == 0) t = t.substr(6);
  if (t.size() >= 2 && (t.front() == '(' || t.front() == '[') &&
      (t.back() == ')' || t.back() == ']'))
    t = t.substr(1, t.size() - 2);
  if (t.size() < 2 || t[0] != 'x') return std::nullopt;
  return parse_int(std::string_view(t).substr(1), 1, kMaxRepeat);
}

// A staff line: [label][| or : or -]tab characters, mostly dashes.
std::optional<TabLine> as_tab_line(const Line& line) {
  std::string_view s = line.text;
  std::size_t at = 0;
  while (at < s.size() && (s[at] == ' ' || s[at] == '\t')) ++at;
  TabLine t;
  t.number = line.number;
  // A label is a note name directly followed by a separator ('|', ':', '-', or space + '|').
  for (std::size_t len : {2u, 1u}) {
    if (at + len >= s.size() || pitch_class(s.substr(at, len)) < 0) continue;
    std::size_t sep = at + len;
    while (sep < s.size() && s[sep] == ' ') ++sep;
    if (sep < s.size() && (s[sep] == '|' || s[sep] == ':' || s[sep] == '-')) {
      t.label = std::string(s.substr(at, len));
      at = sep;
      break;
    }
  }
  if (at < s.size() && (s[at] == '|' || s[at] == ':')) ++at;
  std::string_view body = s.substr(std::min(at, s.size()));
  // Text after the last bar line: a repeat count or a comment, not music.
  const std::size_t last_bar = body.rfind('|');
  if (last_bar != std::string_view::npos) {
    const std::string_view tail = body.substr(last_bar + 1);
    if (const auto r = repeat_count(tail)) {
      t.repeat = r;
      body = body.substr(0, last_bar + 1);
    } else {
      bool music = true;
      for (char c : tail) music &= is_tab_char(c);
      if (!music) body = body.substr(0, last_bar + 1);
    }
  }
  std::size_t dashes = 0, tab = 0, other = 0;
  for (char c : body) {
    dashes += c == '-';
    (is_tab_char(c) ? tab : other) += 1;
  }
  if (dashes < 2 || other * 4 > tab) return std::nullopt;
  t.body = body;
  t.body_column = at + 1;
  return t;
}

// Standard tunings by string count, string 1 (highest) first.
std::vector<int> default_tuning(std::size_t strings) {
  switch (strings) {
  case 4: return {43, 38, 33, 28};             // bass G2 D2 A1 E1
  case 5: return {43, 38, 33, 28, 23};         // 5-string bass with low B0
  case 6: return {64, 59, 55, 50, 45, 40};     // guitar E4 B3 G3 D3 A2 E2
  case 7: return {64, 59, 55, 50, 45, 40, 35}; // 7-string with low B1
  case 8: return {64, 59, 55, 50, 45, 40, 35, 30};
  default: {
    std::vector<int> t = {64, 59, 55, 50, 45, 40, 35, 30};
    while (t.size() < strings) t.push_back(t.back() - 5);
    t.resize(strings);
    return t;
  }
  }
}

// Pitch classes from low to high become MIDI notes: the lowest near the default lowest string,
// each next one the nearest pitch above the previous (1..12 semitones).
std::vector<int> tuning_from_names(const std::vector<int>& low_to_high, std::size_t strings) {
  const int reference = default_tuning(strings).back();
  int midi = reference - 6;
  while ((midi % 12 + 12) % 12 != low_to_high[0]) ++midi;
  std::vector<int> tuning = {midi};
  for (std::size_t i = 1; i < low_to_high.size(); ++i) {
    int next = tuning.back() + 1;
    while (next % 12 != low_to_high[i]) ++next;
    tuning.push_back(next);
  }
  return {tuning.rbegin(), tuning.rend()};
}

// "Tuning: D A D G B E" / "tuning = DADGBE" (low to high): pitch classes, or empty.
std::vector<int> tuning_line(std::string_view text) {
  const std::string lower = ascii_lower(text);
  const std::size_t at = lower.find("tuning");
  if (at == std::string::npos) return {};
  std::vector<int> pcs;
  std::string_view rest = text.substr(at + 6);
  for (std::size_t i = 0; i < rest.size(); ++i) {
    const char c = rest[i];
    if (c == ':' || c == '=' || c == ' ' || c == ',' || c == '-' || c == '\t') continue;
    std::size_t len = (i + 1 < rest.size() && (rest[i + 1] == '#' || rest[i + 1] == 'b')) ? 2 : 1;
    const int pc = pitch_class(rest.substr(i, len));
    if (pc < 0) return {}; // "Tuning: standard", "Drop D": not a list of notes
    pcs.push_back(pc);
    i += len - 1;
  }
  return pcs;
}

// "Capo: 3", "capo 3rd fret", "CAPO on 2": a text line that starts with the word capo, then its
// first number (none, as in "Capo: none": no capo line). Throws for a fret beyond 0..36.
std::optional<int> capo_line(const Line& line, const std::string& path) {
  const std::string lower = ascii_lower(line.text);
  const std::size_t start = lower.find_first_not_of(" \t");
  if (start == std::string::npos || lower.compare(start, 4, "capo") != 0 ||
      (start + 4 < lower.size() && std::isalpha(static_cast<unsigned char>(lower[start + 4]))))
    return std::nullopt;
  std::size_t from = start + 4;
  while (from < lower.size() && !std::isdigit(static_cast<unsigned char>(lower[from]))) ++from;
  if (from == lower.size()) return std::nullopt;
  std::size_t end = from;
  while (end < lower.size() && std::isdigit(static_cast<unsigned char>(lower[end]))) ++end;
  const std::string digits = lower.substr(from, end - from);
  if (digits.size() > 2 || std::stoi(digits) > kMaxCapo)
    fail_at_line(path, line.number, from + 1,
                 "a capo at fret " + digits + ": frets are 0.." + std::to_string(kMaxCapo));
  return std::stoi(digits);
}

// "Tempo: 90", "tempo = 90", "90 bpm" anywhere in a text line.
std::optional<double> tempo_line(std::string_view text) {
  const std::string lower = ascii_lower(text);
  auto number_at = [&](std::size_t from) -> std::optional<double> {
    while (from < lower.size() && !std::isdigit(static_cast<unsigned char>(lower[from]))) {
      if (std::isalpha(static_cast<unsigned char>(lower[from]))) return std::nullopt;
      ++from;
    }
    std::size_t end = from;
    while (end < lower.size() &&
           (std::isdigit(static_cast<unsigned char>(lower[end])) || lower[end] == '.'))
      ++end;
    return parse_decimal(std::string_view(lower).substr(from, end - from), kMinBpm, kMaxBpm);
  };
  if (const std::size_t at = lower.find("tempo"); at != std::string::npos) return number_at(at + 5);
  if (const std::size_t at = lower.find("bpm"); at != std::string::npos) {
    std::size_t start = at;
    while (start > 0 &&
           (lower[start - 1] == ' ' || std::isdigit(static_cast<unsigned char>(lower[start - 1])) ||
            lower[start - 1] == '.'))
      --start;
    return number_at(start);
  }
  return std::nullopt;
}

struct RawNote {
  std::size_t string; // 1-based
  std::size_t column; // body column of the first digit
  Note note;
};

class BlockReader {
public:
  explicit BlockReader(const std::vector<TabLine>& lines) : lines_(lines) {}

  // Reads the notes of the block; `slots` receives the block's length in sixteenths and
  // `slot_of` maps body columns to sixteenths.
  std::vector<RawNote> read() {
    for (const TabLine& l : lines_) columns_ = std::max(columns_, l.body.size());
    slot_of_.assign(columns_ + 1, 0);
    std::size_t slot = 0;
    for (std::size_t c = 0; c < columns_; ++c) {
      slot_of_[c] = slot;
      bool bar = false;
      for (const TabLine& l : lines_) bar |= c < l.body.size() && l.body[c] == '|';
      if (!bar) ++slot;
    }
    slot_of_[columns_] = slot;
    std::vector<RawNote> notes;
    for (std::size_t s = 0; s < lines_.size(); ++s) read_string(s, notes);
    return notes;
  }
  std::size_t slots() const { return slot_of_.back(); }
  std::size_t slot(std::size_t column) const { return slot_of_[column]; }

private:
  static bool digit(std::string_view b, std::size_t i) {
    return i < b.size() && std::isdigit(static_cast<unsigned char>(b[i]));
  }
  // One or two digits at i; advances i.
  int fret_at(std::string_view b, std::size_t& i) const {
    int f = b[i++] - '0';
    if (digit(b, i)) f = f * 10 + (b[i++] - '0');
    return f;
  }

  void read_string(std::size_t s, std::vector<RawNote>& notes) const {
    const std::string_view b = lines_[s].body;
    // The previous note on this string (index into `notes`), for the marks that follow it.
    std::size_t last_index = SIZE_MAX;
    auto last = [&]() -> RawNote* { return last_index == SIZE_MAX ? nullptr : &notes[last_index]; };
    Technique pending = Technique::none; // a mark that belongs to the next note (slide in)
    for (std::size_t i = 0; i < b.size();) {
      const char c = b[i];
      const std::size_t column = i;
      if (digit(b, i) || ((c == '(' || c == '<') && digit(b, i + 1))) {
        const char close = c == '(' ? ')' : c == '<' ? '>' : 0;
        if (close) ++i;
        RawNote n{s + 1, close ? column + 1 : column, Note{}};
        n.note.string = static_cast<int>(s + 1);
        n.note.fret = fret_at(b, i);
        if (close == '>') n.note.techniques |= Technique::harmonic;
        if (close && i < b.size() && b[i] == close) ++i;
        n.note.techniques |= pending;
        pending = Technique::none;
        notes.push_back(n);
        last_index = notes.size() - 1;
        continue;
      }
      ++i;
      const bool next_is_note = digit(b, i);
      switch (c) {
      case 'x':
      case 'X': {
        RawNote n{s + 1, column, Note{}};
        n.note.string = static_cast<int>(s + 1);
        n.note.techniques = Technique::dead_note;
        notes.push_back(n);
        last_index = notes.size() - 1;
        break;
      }
      case 'h':
        if (last()) last()->note.techniques |= Technique::hammer_on;
        break;
      case 'p':
        if (last()) last()->note.techniques |= Technique::pull_off;
        break;
      case '/':
      case '\\':
      case 's': {
        const bool up = c != '\\';
        // Between two notes ("5/7"): a slide; after a note only: slide out; before one: slide in.
        const bool after_note = last() && column > 0 && std::strchr("0123456789)>", b[column - 1]);
        if (after_note && next_is_note)
          last()->note.techniques |= Technique::slide_legato;
        else if (after_note)
          last()->note.techniques |= up ? Technique::slide_out_up : Technique::slide_out_down;
        else if (next_is_note)
          pending = up ? Technique::slide_in_below : Technique::slide_in_above;
        break;
      }
      case 'b':
      case 'r':
        if (last()) bend(*last(), c, b, i);
        break;
      case '~':
      case 'v':
        if (last()) last()->note.techniques |= Technique::vibrato;
        break;
      default: break;
      }
    }
  }

  // "7b9" bends up to the pitch of fret 9 (no target: a full step); "r7" releases to fret 7.
  void bend(RawNote& n, char c, std::string_view b, std::size_t& i) const {
    Note& note = n.note;
    note.techniques |= Technique::bend;
    const double current = note.bend.empty() ? 0.0 : note.bend.back().semitones;
    double target = c == 'b' ? current + 2.0 : 0.0;
    if (digit(b, i)) target = fret_at(b, i) - note.fret;
    if (note.bend.empty()) note.bend.push_back(BendPoint{0, 0});
    note.bend.push_back(BendPoint{0, target});
    // Spread the points evenly over the note.
    const double steps = static_cast<double>(note.bend.size() - 1);
    for (std::size_t k = 0; k < note.bend.size(); ++k)
      note.bend[k].position = static_cast<double>(k) / steps;
  }

  const std::vector<TabLine>& lines_;
  std::size_t columns_ = 0;
  std::vector<std::size_t> slot_of_;
};

} // namespace

Score read_ascii_tab(const std::string& path, const Bytes& bytes, const ReadOptions& options) {
  const std::string_view all(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  const std::vector<Line> lines = split_lines(all);

  Score score;
  score.track_names = {"ASCII tab"};
  std::optional<double> text_tempo;
  std::optional<int> capo;       // from a "Capo:" line: the frets are written from it
  std::vector<int> named_tuning; // from a "Tuning:" line, low to high
  std::vector<std::string> labels;
  std::size_t strings = 0;
  std::size_t block_start_slot = 0; // sixteenths
  std::size_t first_block_line = 0;
  struct Timed {
    Note note;
    std::size_t start, end; // sixteenths
  };
  std::vector<Timed> timed;

  for (std::size_t i = 0; i < lines.size();) {
    std::vector<TabLine> block;
    while (i < lines.size() && block.size() <= kMaxStrings) {
      auto t = as_tab_line(lines[i]);
      if (!t) break;
      block.push_back(*t);
      ++i;
    }
    if (block.size() < kMinStrings || block.size() > kMaxStrings) {
      if (block.size() > kMaxStrings)
        fail_at_line(path, block.front().number, 1, "staff block with more than 12 lines");
      if (block.empty()) {
        if (!text_tempo) text_tempo = tempo_line(lines[i].text);
        if (!capo) capo = capo_line(lines[i], path);
        if (named_tuning.empty()) named_tuning = tuning_line(lines[i].text);
        ++i;
      }
      continue;
    }
    if (strings == 0) {
      strings = block.size();
      first_block_line = block.front().number;
      for (const TabLine& l : block) labels.push_back(l.label);
    } else if (block.size() != strings) {
      fail_at_line(path, block.front().number, 1,
                   "staff block has " + std::to_string(block.size()) + " lines, the first had " +
                       std::to_string(strings));
    }
    std::optional<long> repeat;
    for (const TabLine& l : block)
      if (l.repeat) repeat = l.repeat;
    if (i < lines.size() && !repeat) {
      if (const auto r = repeat_count(lines[i].text)) {
        repeat = r;
        ++i;
      }
    }
    BlockReader reader(block);
    std::vector<RawNote> notes = reader.read();
    // A note lasts until the next column where a note starts, or the end of the block.
    std::vector<std::size_t> starts;
    for (const RawNote& n : notes) starts.push_back(reader.slot(n.column));
    std::sort(starts.begin(), starts.end());
    const std::size_t length = reader.slots();
    if (timed.size() + notes.size() * static_cast<std::size_t>(repeat.value_or(1)) > kMaxNotes)
      fail_at_line(path, block.front().number, 1, "too many notes (more than 1000000)");
    // Each block is one bar of the bar table; a repeated block is a repeat of that bar alone,
    // which played_order() unrolls (the notes are written once).
    Bar bar;
    bar.quarter_position = static_cast<double>(block_start_slot) / 4.0;
    bar.quarters = static_cast<double>(length) / 4.0;
    bar.repeat_start = true;
    bar.repeat_count = static_cast<int>(repeat.value_or(0));
    const int bar_index = static_cast<int>(score.bars.size());
    score.bars.push_back(bar);
    for (const RawNote& n : notes) {
      const std::size_t start = reader.slot(n.column);
      const auto next = std::upper_bound(starts.begin(), starts.end(), start);
      const std::size_t end = next == starts.end() ? length : *next;
      Timed t{n.note, block_start_slot + start, block_start_slot + std::max(end, start + 1)};
      t.note.bar = bar_index;
      timed.push_back(std::move(t));
    }
    block_start_slot += length;
  }
  if (strings == 0)
    fail_at_line(path, 1, 1, "no tab staff found (expected 4 to 12 lines like 'e|---0---|')");

  // Tuning: labels on every line (highest first), else a Tuning: line, else the default.
  score.tuning = default_tuning(strings);
  std::vector<int> from_labels;
  for (auto it = labels.rbegin(); it != labels.rend(); ++it)
    if (!it->empty()) from_labels.push_back(pitch_class(*it));
  if (from_labels.size() == strings)
    score.tuning = tuning_from_names(from_labels, strings);
  else if (named_tuning.size() == strings)
    score.tuning = tuning_from_names(named_tuning, strings);
  else if (!named_tuning.empty())
    fail_at_line(path, first_block_line, 1,
                 "the Tuning line names " + std::to_string(named_tuning.size()) +
                     " strings, the staff has " + std::to_string(strings));
  score.track_tunings = {score.tuning};
  if (capo) score.track_capos = {*capo};

  const double bpm = options.tempo_bpm > 0 ? options.tempo_bpm : text_tempo.value_or(kDefaultBpm);
  TempoMap tempo(bpm);
  score.tempo_map = tempo.to_score();
  for (Timed& t : timed) {
    t.note.onset = tempo.seconds(static_cast<double>(t.start) / 4.0);
    t.note.duration = tempo.seconds(static_cast<double>(t.end) / 4.0) - t.note.onset;
    score.notes.push_back(t.note);
  }
  return score;
}

} // namespace frethand::io
