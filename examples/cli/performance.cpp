#include "performance.hpp"

#include <frethand/io/reader.hpp>
#include <frethand/procedural.hpp>

#include <cstdio>
#include <cstdlib>

namespace frethand::cli {

const char* const kPerformOptionsUsage =
    "  FILE               a tab file in any format `frethand notes` reads\n"
    "  --performer NAME   procedural (fingering planner + IK, no weights)\n"
    "  --tempo BPM        tempo for files that carry none (ASCII tab)\n"
    "  --fps N            frame rate of the animation (default 60)\n"
    "  --track N          only track N (0-based); default: all stringed tracks\n";

namespace {
bool number(const std::string& text, double& out) {
  char* end = nullptr;
  out = std::strtod(text.c_str(), &end);
  return !text.empty() && end && *end == '\0';
}
} // namespace

int parse_perform_options(const Args& args, const char* command, PerformOptions& opt, bool& help) {
  help = false;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    const bool has_value = i + 1 < args.size();
    double v = 0;
    if (a == "--help" || a == "-h") {
      help = true;
      return kExitOk;
    } else if (a == "--json") {
      opt.json = true;
    } else if (a == "-o" && has_value) {
      opt.output = args[++i];
    } else if (a == "--performer" && has_value) {
      opt.performer = args[++i];
      if (opt.performer != "procedural") {
        std::fprintf(stderr, "frethand %s: unknown performer '%s' (available: procedural)\n",
                     command, opt.performer.c_str());
        return kExitUsage;
      }
    } else if ((a == "--tempo" || a == "--fps" || a == "--track") && has_value &&
               number(args[i + 1], v)) {
      ++i;
      if (a == "--tempo" && !(v >= 1 && v <= 2000)) {
        std::fprintf(stderr, "frethand %s: --tempo must be 1..2000 BPM\n", command);
        return kExitUsage;
      }
      if (a == "--fps" && !(v >= 1 && v <= 1000)) {
        std::fprintf(stderr, "frethand %s: --fps must be 1..1000\n", command);
        return kExitUsage;
      }
      if (a == "--track" && !(v >= 0 && v <= 100000 && v == static_cast<int>(v))) {
        std::fprintf(stderr, "frethand %s: --track must be a track index 0, 1, ...\n", command);
        return kExitUsage;
      }
      if (a == "--tempo") opt.tempo_bpm = v;
      if (a == "--fps") opt.fps = v;
      if (a == "--track") opt.track = static_cast<int>(v);
    } else if (!a.empty() && a[0] != '-' && opt.file.empty()) {
      opt.file = a;
    } else {
      std::fprintf(stderr, "frethand %s: bad argument '%s' (see frethand %s --help)\n", command,
                   a.c_str(), command);
      return kExitUsage;
    }
  }
  if (opt.file.empty()) {
    std::fprintf(stderr, "frethand %s: no tab FILE given (see frethand %s --help)\n", command,
                 command);
    return kExitUsage;
  }
  return kExitOk;
}

int perform(const PerformOptions& opt, PerformedTake& take) {
  io::ReadOptions read;
  read.track = opt.track;
  read.tempo_bpm = opt.tempo_bpm;
  try {
    take.score = io::read_score(opt.file, read);
  } catch (const io::ParseError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return kExitBadInput;
  }
  if (take.score.string_count() < 1 || take.score.string_count() > kMaxStrings) {
    std::fprintf(stderr, "%s: %d strings: frethand plays 1..%d\n", opt.file.c_str(),
                 take.score.string_count(), kMaxStrings);
    return kExitBadInput;
  }
  take.board.tuning = take.score.tuning;
  take.hand = HandSkeleton::from_hand_length();
  take.fps = opt.fps;
  ProceduralOptions po;
  po.fps = opt.fps;
  Performance perf = perform_procedural(take.score, take.board, take.hand, po);
  if (!perf.fingering.unplayable.empty())
    std::fprintf(stderr,
                 "%s: warning: %zu notes cannot be fingered together with the notes beside them\n",
                 opt.file.c_str(), perf.fingering.unplayable.size());
  take.poses = std::move(perf.poses);
  return kExitOk;
}

} // namespace frethand::cli
