#include "performance.hpp"

#include <frethand/io/reader.hpp>
#include <frethand/perform/initial_pose.hpp>
#include <frethand/perform/procedural.hpp>
#include <frethand/perform/synthesizer.hpp>
#include <frethand/plan/played_order.hpp>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

namespace frethand::cli {

const char* const kPerformOptionsUsage =
    "  FILE               a tab file in any format `frethand notes` reads\n"
    "  --performer NAME   neural (the paper's network, default) or procedural (planner + IK)\n"
    "  --model PATH       neural: a model file (default: the shipped Baseline)\n"
    "  --no-ik            neural: no IK refinement (the paper's 'before IK')\n"
    "  --tempo BPM        play at BPM: the file's first tempo becomes BPM, later changes keep\n"
    "                     their ratio (ASCII tab, which has none: the tempo)\n"
    "  --fps N            frame rate of the animation (default 60)\n"
    "  --track N          only track N (0-based); default: all stringed tracks\n"
    "  --seed N           procedural: seeds the wrist's drift and the shifts' timing (default 1)\n"
    "  --as-written       each bar once, in written order (default: as played, through\n"
    "                     repeats, alternate endings, D.C./D.S./Coda/Fine)\n";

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
      if (opt.performer != "procedural" && opt.performer != "neural") {
        std::fprintf(stderr, "frethand %s: unknown performer '%s' (neural, procedural)\n", command,
                     opt.performer.c_str());
        return kExitUsage;
      }
    } else if (a == "--model" && has_value) {
      opt.model = args[++i];
    } else if (a == "--no-ik") {
      opt.ik = false;
    } else if (a == "--as-written") {
      opt.as_written = true;
    } else if ((a == "--tempo" || a == "--fps" || a == "--track" || a == "--seed") && has_value &&
               parse_number(args[i + 1], v)) {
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
      if (a == "--seed" && !(v >= 0 && v <= 9e15 && v == std::floor(v))) {
        std::fprintf(stderr, "frethand %s: --seed must be a whole number >= 0\n", command);
        return kExitUsage;
      }
      if (a == "--seed") opt.seed = static_cast<std::uint64_t>(v);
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

std::string default_model_path() {
  // The build tree's shipped model, else the installed copy next to the executable.
  const std::string source = FRETHAND_SOURCE_MODELS "/baseline.fhm";
  if (std::FILE* f = std::fopen(source.c_str(), "rb")) {
    std::fclose(f);
    return source;
  }
  return FRETHAND_INSTALLED_MODELS "/baseline.fhm";
}

namespace {
// tail: seconds after the last note, as the procedural performer renders them.
int perform_neural(const PerformOptions& opt, double tail, PerformedTake& take) {
  const std::string path = opt.model.empty() ? default_model_path() : opt.model;
  nn::Result<Model> model = Model::load(path);
  if (!model) {
    std::fprintf(stderr, "%s: %s\n", path.c_str(), model.error().message.c_str());
    return kExitBadInput;
  }
  SynthesizerOptions so;
  so.fps = opt.fps;
  so.ik = opt.ik;
  so.note_capacity = take.score.notes.size() + 1;
  Synthesizer synth(model.value(), take.board, take.hand, so);
  if (const std::size_t rejected = synth.schedule(take.score))
    std::fprintf(stderr, "%s: warning: %zu notes could not be scheduled\n", opt.file.c_str(),
                 rejected);
  synth.start(initial_pose(take.score, take.board, take.hand));
  const std::size_t frames = frame_count(take.score.end_time() + tail, opt.fps);
  take.poses.resize(frames);
  const bool progress = frames > 20000;
  for (std::size_t k = 0; k < frames; ++k) {
    const SynthFrame& f = synth.step();
    if (!f.network) {
      if (progress) std::fprintf(stderr, "\n");
      std::fprintf(stderr, "%s: the network failed at frame %zu (%.3f s): %s\n", path.c_str(), k,
                   f.time, f.network.message());
      return kExitBadInput;
    }
    take.poses[k] = f.pose;
    if (progress && k % 6000 == 0)
      std::fprintf(stderr, "\r%s: frame %zu / %zu", opt.file.c_str(), k, frames);
  }
  if (progress) std::fprintf(stderr, "\r%s: %zu frames done          \n", opt.file.c_str(), frames);
  return kExitOk;
}
} // namespace

Score read_tab(const std::string& file, io::ReadOptions options) {
  std::vector<std::string> warnings;
  options.warnings = &warnings;
  Score score = io::read_score(file, options);
  for (const std::string& w : warnings)
    std::fprintf(stderr, "%s: warning: %s\n", file.c_str(), w.c_str());
  return score;
}

Score in_played_order(Score score, bool as_written, const std::string& file) {
  if (as_written) return score;
  std::vector<std::string> warnings;
  Score played = played_order(score, &warnings);
  for (const std::string& w : warnings)
    std::fprintf(stderr, "%s: warning: %s\n", file.c_str(), w.c_str());
  return played;
}

int perform(const PerformOptions& opt, PerformedTake& take) {
  io::ReadOptions read;
  read.track = opt.track;
  read.tempo_bpm = opt.tempo_bpm;
  try {
    take.score = in_played_order(read_tab(opt.file, read), opt.as_written, opt.file);
  } catch (const io::ParseError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return kExitBadInput;
  }
  if (const std::size_t untabbed = take.score.notes_without_tab()) {
    std::fprintf(stderr, "%s: %zu notes have a pitch but no string/fret\n", opt.file.c_str(),
                 untabbed);
    return kExitBadInput;
  }
  if (opt.tempo_bpm > 0) take.score.retime_to_bpm(opt.tempo_bpm);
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
  po.seed = opt.seed;
  if (opt.performer == "neural") return perform_neural(opt, po.tail, take);
  Performance perf = perform_procedural(take.score, take.board, take.hand, po);
  if (!perf.fingering.unplayable.empty())
    std::fprintf(stderr,
                 "%s: warning: %zu notes cannot be fingered together with the notes beside them\n",
                 opt.file.c_str(), perf.fingering.unplayable.size());
  take.poses = std::move(perf.poses);
  return kExitOk;
}

} // namespace frethand::cli
