// Reader entry point: format detection, dispatch to the per-format readers (formats.hpp), the
// --track filter, and the one-line error formats of reader.hpp.
#include "errors.hpp"
#include "formats.hpp"
#include "json.hpp"
#include "zip.hpp"

#include <algorithm>
#include <cctype>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string_view>
#include <tuple>

namespace frethand::io {

const char* format_name(Format f) {
  switch (f) {
  case Format::ascii_tab: return "ascii_tab";
  case Format::musicxml: return "musicxml";
  case Format::mxl: return "mxl";
  case Format::gp3: return "gp3";
  case Format::gp4: return "gp4";
  case Format::gp5: return "gp5";
  case Format::gpx: return "gpx";
  case Format::gp7: return "gp7";
  case Format::jams: return "jams";
  case Format::alphatex: return "alphatex";
  case Format::notes_json: return "notes_json";
  case Format::midi: return "midi";
  default: return "unknown";
  }
}

namespace {

// Larger files are refused before they are read: no tab is anywhere near this.
constexpr std::uintmax_t kMaxFileBytes = 256u << 20;

std::string lower_extension(const std::string& path) {
  const std::size_t slash = path.find_last_of("/\\");
  const std::size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string ext = path.substr(dot + 1);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

bool starts_with(const Bytes& b, std::size_t at, const char* text) {
  const std::size_t n = std::strlen(text);
  return b.size() >= at + n && std::memcmp(b.data() + at, text, n) == 0;
}

// GP3-5 start with a byte-length-prefixed version string, "FICHIER GUITAR PRO v5.00".
Format guitar_pro_version(const Bytes& b) {
  for (const char* prefix : {"FICHIER GUITAR PRO v", "CLIPBOARD GUITAR PRO v"}) {
    if (!starts_with(b, 1, prefix)) continue;
    const std::size_t at = 1 + std::strlen(prefix);
    if (at >= b.size()) return Format::unknown;
    switch (b[at]) {
    case '3': return Format::gp3;
    case '4': return Format::gp4;
    case '5': return Format::gp5;
    default: return Format::unknown;
    }
  }
  return Format::unknown;
}

// The first bytes of a text file after a UTF-8 byte order mark and white space.
std::string text_head(const Bytes& b, std::size_t n) {
  std::size_t at = starts_with(b, 0, "\xEF\xBB\xBF") ? 3 : 0;
  while (at < b.size() && std::isspace(b[at])) ++at;
  return std::string(b.begin() + static_cast<std::ptrdiff_t>(at),
                     b.begin() + static_cast<std::ptrdiff_t>(std::min(b.size(), at + n)));
}

// A MusicXML document names its root early (after the XML declaration, DOCTYPE and comments).
bool looks_like_musicxml(const Bytes& b) {
  const std::string head = text_head(b, 4096);
  return !head.empty() && head[0] == '<' &&
         (head.find("<score-partwise") != std::string::npos ||
          head.find("<score-timewise") != std::string::npos);
}

// ASCII tab: some line holds a string label or bar followed by a run of dashes ("e|---").
bool looks_like_ascii_tab(const Bytes& b) {
  const std::string head = text_head(b, 1 << 16);
  return head.find("|--") != std::string::npos || head.find("|-") != std::string::npos;
}

// The docs save what `frethand notes --json` writes as *.notes.json, a name that decides the
// format whatever the content; the suffix is checked without case, like the extensions.
bool named_notes_json(const std::string& path) {
  constexpr std::string_view suffix = ".notes.json";
  if (path.size() < suffix.size()) return false;
  for (std::size_t i = 0; i < suffix.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(path[path.size() - suffix.size() + i])) !=
        suffix[i])
      return false;
  return true;
}

// Notes JSON and JAMS are both one JSON object and neither has a fixed first member, so the
// members decide: notes JSON has "tuning" and "notes", JAMS always has "annotations". That costs
// one more parse, linear in the size of the file. Text that does not parse goes to the JAMS
// reader, whose first step reports the same JSON error.
bool has_notes_json_members(const std::string& path, const Bytes& b) {
  std::string_view text(reinterpret_cast<const char*>(b.data()), b.size());
  if (starts_with(b, 0, "\xEF\xBB\xBF")) text.remove_prefix(3);
  try {
    const JsonValue root = parse_json(path, text);
    return root.find("tuning") && root.find("notes") && !root.find("annotations");
  } catch (const ParseError&) {
    return false;
  }
}

// The same fret on the same string at the same time written twice (twice in a chord, or in two
// voices) is one fretting: keep one note with the longer duration and the union of the marks.
// Pitch-only notes (string 0) are the same note when their pitch is.
void merge_duplicates(Score& score) {
  std::stable_sort(score.notes.begin(), score.notes.end(), [](const Note& a, const Note& b) {
    return std::tie(a.track, a.string, a.fret, a.pitch, a.onset) <
           std::tie(b.track, b.string, b.fret, b.pitch, b.onset);
  });
  std::vector<Note> kept;
  for (Note& n : score.notes) {
    if (!kept.empty()) {
      Note& k = kept.back();
      if (k.track == n.track && k.string == n.string && k.fret == n.fret && k.pitch == n.pitch &&
          k.onset == n.onset) {
        k.duration = std::max(k.duration, n.duration);
        k.techniques |= n.techniques;
        if (!k.finger) k.finger = n.finger;
        if (k.bend.empty()) k.bend = std::move(n.bend);
        continue;
      }
    }
    kept.push_back(std::move(n));
  }
  score.notes = std::move(kept);
}

} // namespace

Format detect_format(const std::string& path, const Bytes& bytes) {
  const std::string ext = lower_extension(path);
  if (const Format gp = guitar_pro_version(bytes); gp != Format::unknown) return gp;
  if (starts_with(bytes, 0, "BCFZ") || starts_with(bytes, 0, "BCFS")) return Format::gpx;
  if (starts_with(bytes, 0, "MThd")) return Format::midi;
  if (starts_with(bytes, 0, "PK\x03\x04")) {
    if (zip_has_entry(bytes, "Content/score.gpif")) return Format::gp7;
    if (zip_has_entry(bytes, "META-INF/container.xml")) return Format::mxl;
    if (ext == "mxl") return Format::mxl;
    return Format::gp7; // a zip named anything else: let the GP7 reader say what is missing
  }
  if (looks_like_musicxml(bytes)) return Format::musicxml;
  const std::string head = text_head(bytes, 64);
  if (named_notes_json(path)) return Format::notes_json;
  if (!head.empty() && head[0] == '{' && (ext == "jams" || ext == "json" || ext.empty()))
    return ext != "jams" && has_notes_json_members(path, bytes) ? Format::notes_json : Format::jams;
  // Extension hints for text formats whose content has no magic.
  if (ext == "atex" || ext == "alphatex") return Format::alphatex;
  if (ext == "jams") return Format::jams;
  if (ext == "json") return Format::notes_json; // JSON that is no object: our own format says so
  if (ext == "xml" || ext == "musicxml") return Format::musicxml;
  if (ext == "tab" || ext == "txt") return Format::ascii_tab;
  if (ext == "gp3") return Format::gp3;
  if (ext == "gp4") return Format::gp4;
  if (ext == "gp5") return Format::gp5;
  if (ext == "gpx") return Format::gpx;
  if (ext == "gp") return Format::gp7;
  if (ext == "mid" || ext == "midi") return Format::midi;
  if (!head.empty() && head[0] == '\\') return Format::alphatex; // alphaTex starts with \tags
  if (looks_like_ascii_tab(bytes)) return Format::ascii_tab;
  return Format::unknown;
}

Score read_score_from_bytes(const std::string& path, const Bytes& bytes,
                            const ReadOptions& options) {
  Score score;
  const Format format = detect_format(path, bytes);
  switch (format) {
  case Format::ascii_tab: score = read_ascii_tab(path, bytes, options); break;
  case Format::musicxml: score = read_musicxml(path, bytes, options); break;
  case Format::mxl: score = read_mxl(path, bytes, options); break;
  case Format::gp3: score = read_gp3(path, bytes, options); break;
  case Format::gp4: score = read_gp4(path, bytes, options); break;
  case Format::gp5: score = read_gp5(path, bytes, options); break;
  case Format::gpx: score = read_gpx(path, bytes, options); break;
  case Format::gp7: score = read_gp7(path, bytes, options); break;
  case Format::jams: score = read_jams(path, bytes, options); break;
  case Format::alphatex: score = read_alphatex(path, bytes, options); break;
  case Format::notes_json: score = read_notes_json(path, bytes, options); break;
  case Format::midi: score = read_midi(path, bytes, options); break;
  default:
    fail_at_offset(path, 0,
                   "unknown tab format (expected ASCII tab, MusicXML, .mxl, GP3-5, "
                   "GPX, GP7/8, GuitarSet JAMS, alphaTex, frethand notes JSON or MIDI)");
  }
  // Readers of tabbed formats leave the pitch to the tuning, before --track replaces `tuning`.
  for (Note& n : score.notes)
    if (n.pitch < 0) n.pitch = tab_pitch(score, n);
  if (options.track >= 0) {
    const int count = static_cast<int>(score.track_names.size());
    if (options.track >= count)
      fail_at_offset(path, 0,
                     "--track " + std::to_string(options.track) + " does not exist (the file has " +
                         std::to_string(count) + " track" + (count == 1 ? "" : "s") + ")");
    score.notes.erase(std::remove_if(score.notes.begin(), score.notes.end(),
                                     [&](const Note& n) { return n.track != options.track; }),
                      score.notes.end());
    if (static_cast<std::size_t>(options.track) < score.track_tunings.size() &&
        !score.track_tunings[options.track].empty())
      score.tuning = score.track_tunings[options.track];
  }
  // Notes JSON holds a reader's Score, merged already. Merging sorts by fret, which would reorder
  // notes that share an onset and a string; the stable sort_notes() keeps them as written.
  if (format != Format::notes_json) merge_duplicates(score);
  score.sort_notes();
  return score;
}

Score read_score(const std::string& path, const ReadOptions& options) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) fail_at_offset(path, 0, "not a readable file");
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) fail_at_offset(path, 0, "cannot open file");
  const std::streamoff size = in.tellg();
  if (size < 0) fail_at_offset(path, 0, "cannot read file");
  if (static_cast<std::uintmax_t>(size) > kMaxFileBytes)
    fail_at_offset(path, 0, "file too large for a tab (" + std::to_string(size) + " bytes)");
  Bytes bytes(static_cast<std::size_t>(size));
  in.seekg(0);
  if (size > 0 && !in.read(reinterpret_cast<char*>(bytes.data()), size))
    fail_at_offset(path, 0, "cannot read file");
  return read_score_from_bytes(path, bytes, options);
}

} // namespace frethand::io
