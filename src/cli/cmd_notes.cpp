// `frethand notes FILE [--track N] [--tempo BPM] [--as-written] [--json]`: the notes a tab file
// holds, after format detection, tie merging and --track selection (frethand::io::read_score),
// with strings and frets for the notes that have only a pitch (string_assignment.hpp) unless
// --unplaced, as played through repeats and jumps (played_order.hpp) unless --as-written.
#include "command.hpp"
#include "performance.hpp"

#include <frethand/io/notes_json.hpp>
#include <frethand/io/reader.hpp>

#include <cstdio>
#include <cstdlib>
#include <string>

namespace {

constexpr const char* kUsage =
    "usage: frethand notes FILE [--track N] [--tempo BPM] [--as-written] [--json] [--unplaced]\n"
    "                      [--tuning LIST] [--capo N] [--reassign]\n"
    "  FILE         ASCII tab, MusicXML (.xml/.musicxml/.mxl), Guitar Pro 3-5/6/7-8, GuitarSet\n"
    "               JAMS, alphaTex, MIDI (.mid: pitches, placed on strings) or this\n"
    "               command's --json output (name it *.notes.json or *.json); the format is\n"
    "               detected from the content\n"
    "  --track N    only track N (0-based, as in the file); default: all stringed tracks\n"
    "               (MIDI: the first guitar track)\n"
    "  --tempo BPM  tempo for files that carry none (ASCII tab: one dash column = a 16th)\n"
    "  --as-written each bar once, in written order (default: as played, through repeats,\n"
    "               alternate endings, D.C./D.S./Coda/Fine)\n"
    "  --json       one JSON line: {\"tuning\",\"track_tunings\",\"tempo_bpm\",\"played_bars\",\n"
    "               \"notes\":[...]}; a note's \"bar\" is the written bar it stands in (0-based,\n"
    "               -1 for formats without bars; the table below counts bars from 1)\n"
    "  --unplaced   notes with only a pitch (MIDI, MusicXML without TAB) as read: string 0,\n"
    "               fret 0 (default: placed on strings and frets as the options below say)\n";

int run_notes(const frethand::cli::Args& args) {
  using namespace frethand::cli;
  TabInput input;
  std::string file;
  bool json = false, unplaced = false, help = false;
  const auto own = [&](const Args& all, std::size_t& i) {
    if (all[i] != "--unplaced" && all[i] != "--json") return kNotOwnOption;
    (all[i] == "--json" ? json : unplaced) = true;
    return kExitOk;
  };
  if (const int rc = parse_tab_command(args, "notes", file, input, own, help);
      rc != kExitOk || help) {
    if (help) std::printf("%s%s", kUsage, kPlacementUsage);
    return rc;
  }
  const PlacementOptions& placement = input.placement;
  if (unplaced && (placement.reassign || placement.capo || !placement.tuning.empty())) {
    std::fputs("frethand notes: --unplaced places nothing: drop --tuning, --capo, --reassign\n",
               stderr);
    return kExitUsage;
  }
  frethand::Score score;
  try {
    score = unplaced ? in_played_order(read_tab(file, input.read), input.as_written, file)
                     : load_tab(file, input);
  } catch (const frethand::io::ParseError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return kExitBadInput;
  }
  if (json) {
    std::fputs(frethand::io::notes_json(score).c_str(), stdout);
    return kExitOk;
  }
  std::printf("%zu notes, %d strings, %.6g BPM at the start\n", score.notes.size(),
              score.string_count(), score.initial_bpm());
  std::printf("%10s %10s %6s %4s %5s %6s %5s %5s  techniques\n", "onset", "duration", "string",
              "fret", "pitch", "finger", "track", "bar");
  for (const frethand::Note& n : score.notes) {
    std::string tech;
    for (const char* name : frethand::io::technique_names(n.techniques))
      tech += std::string(tech.empty() ? "" : ",") + name;
    std::printf("%10.4f %10.4f %6d %4d %5d %6s %5d %5s  %s\n", n.onset, n.duration, n.string,
                n.fret, n.pitch, n.finger ? std::to_string(*n.finger).c_str() : "-", n.track,
                n.bar >= 0 ? std::to_string(n.bar + 1).c_str() : "-", tech.c_str());
  }
  return kExitOk;
}

} // namespace

FRETHAND_COMMAND(notes, "print the notes of a tab file (--json for the machine form)", run_notes);
