// ASCII tab writer; see include/frethand/io/tab_writer.hpp and docs/ascii_tab.md (the reader's
// timing rule: one column a sixteenth note, bar lines take no time, a note lasts until the next
// onset on any string).
#include "tab_layout.hpp"
#include "timing.hpp"

#include <frethand/core/tuning.hpp>
#include <frethand/io/tab_writer.hpp>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <stdexcept>
#include <vector>

namespace frethand::io {
namespace {

constexpr long kSixteenth = layout::kTicksPerQuarter / 4;
constexpr int kColumnsPerSixteenth[] = {1, 2, 3, 4, 5, 6, 8, 10, 12, 16};
constexpr std::size_t kBlockWidth = 72; // columns of music per staff block, about

struct Onset {
  long tick; // from the start
  long bar_end;
  int string;
  std::string text; // the fret, or x for a dead note
};

// Whether `columns` per sixteenth puts every onset on a column, leaves a dash after every note
// before the next one on its string (two digits in a row read as one fret) and keeps every note
// inside its bar.
bool fits(const std::vector<Onset>& onsets, long columns) {
  std::vector<const Onset*> last; // per string: its latest note so far (onsets come by time)
  for (const Onset& o : onsets) {
    if ((o.tick * columns) % kSixteenth != 0 ||
        (o.bar_end - o.tick) * columns / kSixteenth < static_cast<long>(o.text.size()))
      return false;
    if (last.size() < static_cast<std::size_t>(o.string)) last.resize(o.string, nullptr);
    const Onset*& before = last[static_cast<std::size_t>(o.string - 1)];
    if (before && o.tick * columns / kSixteenth <=
                      before->tick * columns / kSixteenth + static_cast<long>(before->text.size()))
      return false;
    before = &o;
  }
  return true;
}

std::string label_of(int midi, bool lower) {
  std::string name = pitch_name(midi);
  name.erase(
      std::find_if(name.begin(), name.end(),
                   [](char c) { return std::isdigit(static_cast<unsigned char>(c)) || c == '-'; }),
      name.end());
  if (lower) name[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(name[0])));
  return name;
}

} // namespace

std::string write_ascii_tab(const Score& score, const TabWriteOptions& options,
                            TabWriteWarnings* warnings) {
  layout::Layout laid;
  try {
    laid = layout::lay_out(score);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("write_ascii_tab: ") + e.what());
  }
  const auto warn = [&](const std::string& w) {
    if (warnings) warnings->push_back(w);
  };
  if (laid.moved)
    warn(std::to_string(laid.moved) +
         " onsets or ends moved to the nearest note value that can be written");
  if (laid.tracks.empty()) laid.tracks.emplace_back(), laid.tracks.back().tuning = score.tuning;
  if (laid.tracks.size() > 1)
    warn("ASCII tab holds one guitar: only track " + std::to_string(laid.tracks[0].track) +
         " is written (--track N picks another)");
  const layout::LaidTrack& track = laid.tracks.front();
  const int strings = static_cast<int>(track.tuning.size());
  if (strings < 4 || strings > 12)
    throw std::invalid_argument("write_ascii_tab: ASCII tab staves have 4..12 strings");

  // The onsets, sorted by time then string; tempo changes the format cannot hold.
  std::vector<Onset> onsets;
  std::size_t tempo_changes = 0;
  for (const layout::LaidBar& bar : track.bars)
    for (const auto& voice : bar.voices)
      for (const layout::LaidBeat& beat : voice) {
        tempo_changes += beat.tempo > 0;
        for (const layout::LaidNote& n : beat.notes)
          if (!n.tie_in)
            onsets.push_back(Onset{bar.start + beat.start, bar.start + bar.length, n.note->string,
                                   has(n.note->techniques, Technique::dead_note)
                                       ? "x"
                                       : std::to_string(n.note->fret)});
      }
  std::stable_sort(onsets.begin(), onsets.end(), [](const Onset& a, const Onset& b) {
    return a.tick < b.tick || (a.tick == b.tick && a.string < b.string);
  });
  // One string holds one note at a time: of two at one onset the higher fret is written.
  std::size_t shared = 0;
  for (std::size_t i = 1; i < onsets.size(); ++i) {
    Onset& before = onsets[i - 1];
    if (onsets[i].tick != before.tick || onsets[i].string != before.string) continue;
    if (onsets[i].text.size() > before.text.size() ||
        (onsets[i].text.size() == before.text.size() && onsets[i].text > before.text))
      before.text = onsets[i].text;
    onsets.erase(onsets.begin() + static_cast<std::ptrdiff_t>(i--));
    ++shared;
  }
  if (shared)
    warn(std::to_string(shared) + " notes share a string and an onset with another: only the "
                                  "higher fret is written");
  if (tempo_changes)
    warn("ASCII tab holds one tempo: " + std::to_string(tempo_changes) +
         " later tempo changes are not written, the notes after them sound at the first tempo");
  // Columns per sixteenth: the fewest that fit, within the tempo the readers accept.
  long columns = 0, most = 1;
  for (long c : kColumnsPerSixteenth) {
    if (laid.bpm * static_cast<double>(c) > kMaxBpm) break;
    most = c;
    if (!columns && fits(onsets, c)) columns = c;
  }
  if (!columns) {
    columns = most;
    warn("some notes fall between the columns of ASCII tab: moved to the nearest column");
  }
  for (const layout::LaidBar& bar : track.bars)
    if ((bar.length * columns) % kSixteenth != 0)
      throw std::invalid_argument("write_ascii_tab: a bar is no whole number of columns long");
  const auto column_of = [&](long tick) { return (tick * columns + kSixteenth / 2) / kSixteenth; };

  char tempo[48];
  std::snprintf(tempo, sizeof tempo, "Tempo: %.6g", laid.bpm * static_cast<double>(columns));
  std::string out = tempo;
  if (columns > 1) out += " (each sixteenth note takes " + std::to_string(columns) + " columns)";
  out += "\n";
  if (track.capo) out += "Capo: " + std::to_string(track.capo) + "\n";
  out += options.title + "\n";

  // String labels: note names, the highest string in lower case where it shares the lowest's.
  std::vector<std::string> labels;
  std::size_t width = 0;
  for (int s = 0; s < strings; ++s) {
    const bool lower =
        s == 0 && label_of(track.tuning[0], false) ==
                      label_of(track.tuning[static_cast<std::size_t>(strings - 1)], false);
    labels.push_back(label_of(track.tuning[static_cast<std::size_t>(s)], lower));
    width = std::max(width, labels.back().size());
  }

  std::size_t next = 0; // first onset not yet written
  for (std::size_t first = 0; first < track.bars.size();) {
    // Bars of this block: as many as fit the width, at least one.
    std::size_t last = first;
    long block_columns = 0;
    do {
      block_columns += track.bars[last].length * columns / kSixteenth + 1;
      ++last;
    } while (last < track.bars.size() &&
             block_columns + track.bars[last].length * columns / kSixteenth + 1 <=
                 static_cast<long>(kBlockWidth));
    std::vector<std::string> lines(static_cast<std::size_t>(strings));
    for (int s = 0; s < strings; ++s)
      lines[static_cast<std::size_t>(s)] =
          labels[static_cast<std::size_t>(s)] +
          std::string(width - labels[static_cast<std::size_t>(s)].size(), ' ') + "|";
    for (std::size_t b = first; b < last; ++b) {
      const layout::LaidBar& bar = track.bars[b];
      const long from = column_of(bar.start);
      const long count = bar.length * columns / kSixteenth;
      std::vector<std::string> cells(static_cast<std::size_t>(strings),
                                     std::string(static_cast<std::size_t>(count), '-'));
      for (; next < onsets.size() && onsets[next].tick < bar.start + bar.length; ++next) {
        const Onset& o = onsets[next];
        std::string& cell = cells[static_cast<std::size_t>(o.string - 1)];
        const long at = std::min(column_of(o.tick) - from, count - 1);
        for (std::size_t k = 0; k < o.text.size() && at + static_cast<long>(k) < count; ++k)
          cell[static_cast<std::size_t>(at) + k] = o.text[k];
      }
      for (int s = 0; s < strings; ++s)
        lines[static_cast<std::size_t>(s)] += cells[static_cast<std::size_t>(s)] + "|";
    }
    out += "\n";
    for (const std::string& l : lines) out += l + "\n";
    first = last;
  }
  return out;
}

} // namespace frethand::io
