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
  frethand::io::ReadOptions options;
  std::string file;
  bool json = false, as_written = false, unplaced = false;
  PlacementOptions placement;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    double v = 0;
    int rc = kExitOk;
    if (a == "--help" || a == "-h") {
      std::printf("%s%s", kUsage, kPlacementUsage);
      return kExitOk;
    } else if (parse_placement_option(args, i, "notes", placement, rc)) {
      if (rc != kExitOk) return rc;
    } else if (a == "--unplaced") {
      unplaced = true;
    } else if (a == "--json") {
      json = true;
    } else if (a == "--as-written") {
      as_written = true;
    } else if ((a == "--track" || a == "--tempo") && i + 1 < args.size() &&
               parse_number(args[i + 1], v)) {
      ++i;
      if (a == "--track") {
        if (v < 0 || v > 100000 || v != static_cast<int>(v)) {
          std::fputs("frethand notes: --track must be a track index 0, 1, ...\n", stderr);
          return kExitUsage;
        }
        options.track = static_cast<int>(v);
      } else {
        if (!(v >= 1 && v <= 2000)) {
          std::fputs("frethand notes: --tempo must be 1..2000 BPM\n", stderr);
          return kExitUsage;
        }
        options.tempo_bpm = v;
      }
    } else if (!a.empty() && a[0] != '-' && file.empty()) {
      file = a;
    } else {
      std::fprintf(stderr, "frethand notes: bad argument '%s'\n%s", a.c_str(), kUsage);
      return kExitUsage;
    }
  }
  if (file.empty()) {
    std::fputs(kUsage, stderr);
    return kExitUsage;
  }
  if (unplaced && (placement.reassign || placement.capo > 0 || !placement.tuning.empty())) {
    std::fputs("frethand notes: --unplaced places nothing: drop --tuning, --capo, --reassign\n",
               stderr);
    return kExitUsage;
  }
  frethand::Score score;
  try {
    score = unplaced ? in_played_order(read_tab(file, options), as_written, file)
                     : load_tab(file, options, placement, as_written);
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
