#include "performance.hpp"

#include <frethand/core/picking_hand.hpp>
#include <frethand/io/reader.hpp>
#include <frethand/perform/initial_pose.hpp>
#include <frethand/perform/procedural.hpp>
#include <frethand/perform/synthesizer.hpp>
#include <frethand/plan/played_order.hpp>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace frethand::cli {

const char* const kPlacementUsage =
    "  --tuning LIST      strings for notes placed from their pitch, lowest first: names or MIDI\n"
    "                     numbers, such as E2,A2,D3,G3,B3,E4 (default: the file's, else that);\n"
    "                     a tab written for another tuning is placed again\n"
    "  --capo N           capo at fret N (default: the file's): frets count from the capo, as\n"
    "                     Guitar Pro writes them (0 is the open string under it); a tab written\n"
    "                     for another capo is placed again\n"
    "  --reassign         place every note from its pitch, also those the file gives a tab\n"
    "                     (notes without one are always placed)\n";

const char* const kPerformOptionsUsage =
    "  FILE               a tab file in any format `frethand notes` reads\n"
    "  --performer NAME   neural (the paper's network, default) or procedural (planner + IK)\n"
    "  --model PATH       neural: a model file (default: the shipped Baseline)\n"
    "  --no-ik            neural: no IK refinement (the paper's 'before IK')\n"
    "  --wrist-smoothing SIGMA\n"
    "                     neural, a model without pose history (Notes Only): the wrist shown is\n"
    "                     a centred Gaussian average of the network's, SIGMA frames (default 3;\n"
    "                     0: the network's own)\n"
    "  --weights f32|f16  neural: keep the weights as fp32 (default) or half precision (half the\n"
    "                     memory; sums stay fp32)\n"
    "  --tempo BPM        play at BPM: the file's first tempo becomes BPM, later changes keep\n"
    "                     their ratio (ASCII tab, which has none: the tempo)\n"
    "  --fps N            frame rate of the animation (default 60)\n"
    "  --picking MODE     the picking hand (eval: its plucks; play, view, render: its motion):\n"
    "                     pick, fingers or auto (default: fingers where the piece has\n"
    "                     independent voices or a sustained bass, else pick)\n"
    "  --hands both|left  play, view, render: both hands (default), the picking hand with its\n"
    "                     plectrum when it plays with a pick; left: the fretting hand alone\n"
    "  --track N          only track N (0-based); default: all stringed tracks\n"
    "  --seed N           procedural: seeds the wrist's drift and the shifts' timing (default 1)\n"
    "  --as-written       each bar once, in written order (default: as played, through\n"
    "                     repeats, alternate endings, D.C./D.S./Coda/Fine)\n";

bool parse_tab_input_option(const Args& args, std::size_t& i, const char* command, TabInput& input,
                            int& rc) {
  rc = kExitOk;
  const std::string& a = args[i];
  PlacementOptions& placement = input.placement;
  if (a == "--reassign" || a == "--as-written") {
    (a == "--reassign" ? placement.reassign : input.as_written) = true;
    return true;
  }
  if (a != "--tuning" && a != "--capo" && a != "--track" && a != "--tempo") return false;
  if (i + 1 >= args.size()) {
    std::fprintf(stderr, "frethand %s: %s needs a value\n", command, a.c_str());
    rc = kExitUsage;
    return true;
  }
  const std::string& value = args[++i];
  double v = 0;
  const bool number = parse_number(value, v);
  const bool whole = number && v == static_cast<int>(v);
  const auto bad = [&](const char* rule) {
    std::fprintf(stderr, "frethand %s: %s must be %s\n", command, a.c_str(), rule);
    rc = kExitUsage;
    return true;
  };
  if (a == "--capo") {
    if (!whole || !(v >= 0 && v <= 20)) return bad("a fret 0..20");
    placement.capo = static_cast<int>(v);
    return true;
  }
  if (a == "--track") {
    if (!whole || !(v >= 0 && v <= 100000)) return bad("a track index 0, 1, ...");
    input.read.track = static_cast<int>(v);
    return true;
  }
  if (a == "--tempo") {
    if (!number || !(v >= 1 && v <= 2000)) return bad("1..2000 BPM");
    input.read.tempo_bpm = v;
    return true;
  }
  std::vector<int> lowest_first;
  std::size_t start = 0;
  while (start <= value.size()) {
    const std::size_t comma = std::min(value.find(',', start), value.size());
    const std::string name = value.substr(start, comma - start);
    double midi_number = 0;
    int midi = midi_from_pitch_name(name);
    if (midi < 0 && parse_number(name, midi_number) && midi_number >= 0 && midi_number <= 127 &&
        midi_number == static_cast<int>(midi_number))
      midi = static_cast<int>(midi_number);
    if (midi < 0) {
      std::fprintf(stderr,
                   "frethand %s: --tuning: '%s' is no pitch (names such as E2 or F#3, or MIDI "
                   "numbers, lowest string first)\n",
                   command, name.c_str());
      rc = kExitUsage;
      return true;
    }
    lowest_first.push_back(midi);
    start = comma + 1;
  }
  if (lowest_first.size() > static_cast<std::size_t>(kMaxStrings)) {
    std::fprintf(stderr, "frethand %s: --tuning: 1..%d strings\n", command, kMaxStrings);
    rc = kExitUsage;
    return true;
  }
  placement.tuning.assign(lowest_first.rbegin(), lowest_first.rend());
  return true;
}

int parse_tab_command(const Args& args, const char* command, std::string& file, TabInput& input,
                      const OwnOption& own, bool& help) {
  help = false;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    int rc = kExitOk;
    if (a == "--help" || a == "-h") {
      help = true;
      return kExitOk;
    } else if (parse_tab_input_option(args, i, command, input, rc) ||
               (rc = own(args, i)) != kNotOwnOption) {
      if (rc != kExitOk) return rc;
    } else if (!a.empty() && a[0] != '-' && file.empty()) {
      file = a;
    } else {
      std::fprintf(stderr, "frethand %s: bad argument '%s' (see frethand %s --help)\n", command,
                   a.c_str(), command);
      return kExitUsage;
    }
  }
  if (file.empty()) {
    std::fprintf(stderr, "frethand %s: no tab FILE given (see frethand %s --help)\n", command,
                 command);
    return kExitUsage;
  }
  return kExitOk;
}

int parse_perform_options(const Args& args, const char* command, PerformOptions& opt, bool& help) {
  const auto own = [&](const Args& all, std::size_t& i) {
    const std::string& a = all[i];
    const bool has_value = i + 1 < all.size();
    double v = 0;
    if (a == "--json") {
      opt.json = true;
    } else if (a == "-o" && has_value) {
      opt.output = all[++i];
    } else if (a == "--performer" && has_value) {
      opt.performer = all[++i];
      if (opt.performer != "procedural" && opt.performer != "neural") {
        std::fprintf(stderr, "frethand %s: unknown performer '%s' (neural, procedural)\n", command,
                     opt.performer.c_str());
        return kExitUsage;
      }
    } else if (a == "--model" && has_value) {
      opt.model = all[++i];
    } else if (a == "--hands" && std::string(command) != "eval") {
      if (!has_value || (all[i + 1] != "left" && all[i + 1] != "both")) {
        std::fprintf(stderr, "frethand %s: --hands takes left or both\n", command);
        return kExitUsage;
      }
      opt.both_hands = all[++i] == "both";
    } else if (a == "--picking") {
      if (!has_value || !parse_picking_mode(all[++i], opt.picking)) {
        std::fprintf(stderr, "frethand %s: --picking must be pick, fingers or auto\n", command);
        return kExitUsage;
      }
    } else if (a == "--no-ik") {
      opt.ik = false;
    } else if (a == "--weights" && has_value) {
      const std::string& w = all[++i];
      if (w != "f32" && w != "f16") {
        std::fprintf(stderr, "frethand %s: --weights must be f32 or f16, not '%s'\n", command,
                     w.c_str());
        return kExitUsage;
      }
      opt.weights = w == "f16" ? nn::WeightStorage::f16 : nn::WeightStorage::f32;
    } else if ((a == "--fps" || a == "--seed" || a == "--wrist-smoothing") && has_value &&
               parse_number(all[i + 1], v)) {
      ++i;
      if (a == "--wrist-smoothing" && !(v >= 0 && v <= 30)) {
        std::fprintf(stderr, "frethand %s: --wrist-smoothing must be 0..30 frames\n", command);
        return kExitUsage;
      }
      if (a == "--fps" && !(v >= 1 && v <= 1000)) {
        std::fprintf(stderr, "frethand %s: --fps must be 1..1000\n", command);
        return kExitUsage;
      }
      if (a == "--seed" && !(v >= 0 && v <= 9e15 && v == std::floor(v))) {
        std::fprintf(stderr, "frethand %s: --seed must be a whole number >= 0\n", command);
        return kExitUsage;
      }
      if (a == "--seed") opt.seed = static_cast<std::uint64_t>(v);
      if (a == "--wrist-smoothing") opt.wrist_smoothing = v;
      if (a == "--fps") opt.fps = v;
    } else {
      return kNotOwnOption;
    }
    return kExitOk;
  };
  return parse_tab_command(args, command, opt.file, opt.input, own, help);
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

SynthesizerOptions synthesizer_options(const PerformOptions& opt) {
  SynthesizerOptions so;
  so.fps = opt.fps;
  so.ik = opt.ik;
  so.wrist_smoothing = opt.wrist_smoothing;
  return so;
}

nn::Result<Model> load_model(std::string& path, nn::WeightStorage weights) {
  if (path.empty()) path = default_model_path();
  nn::Result<Model> model = Model::load(path, ModelOptions{false, weights});
  if (!model) std::fprintf(stderr, "%s: %s\n", path.c_str(), model.error().message.c_str());
  return model;
}

namespace {
// tail: seconds after the last note, as the procedural performer renders them.
int perform_neural(const PerformOptions& opt, double tail, PerformedTake& take) {
  std::string path = opt.model;
  nn::Result<Model> model = load_model(path, opt.weights);
  if (!model) return kExitBadInput;
  SynthesizerOptions so = synthesizer_options(opt);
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

namespace {
// What assign_strings() had to leave out (notes, fingers), on stderr.
void report_left_out(const std::string& file, const StringAssignmentReport& report) {
  constexpr std::size_t kListed = 20;
  for (std::size_t i = 0; i < report.dropped.size() && i < kListed; ++i) {
    const DroppedNote& d = report.dropped[i];
    std::string where = "track " + std::to_string(d.note.track);
    if (d.note.bar >= 0) where = "bar " + std::to_string(d.note.bar + 1) + ", " + where;
    std::fprintf(stderr, "%s: warning: the note %s at %.3f s (%s) is dropped: %s\n", file.c_str(),
                 d.note.pitch >= 0 ? pitch_name(d.note.pitch).c_str() : "without a pitch",
                 d.note.onset, where.c_str(), d.reason.c_str());
  }
  if (report.dropped.size() > kListed)
    std::fprintf(stderr, "%s: warning: ... and %zu more\n", file.c_str(),
                 report.dropped.size() - kListed);
  if (!report.dropped.empty())
    std::fprintf(stderr, "%s: warning: %zu notes dropped: no place on the strings\n", file.c_str(),
                 report.dropped.size());
}
} // namespace

Score load_tab(const std::string& file, const TabInput& input) {
  const PlacementOptions& placement = input.placement;
  Score score = read_tab(file, input.read);
  if (score.notes_without_tab() > 0 || placement.reassign || placement.capo ||
      !placement.tuning.empty()) {
    StringAssignmentOptions options;
    options.tuning = placement.tuning;
    options.capo = placement.capo;
    options.reassign_all = placement.reassign;
    try {
      report_left_out(file, assign_strings(score, options));
    } catch (const std::invalid_argument& e) {
      throw io::ParseError(file + ": " + e.what());
    }
  }
  return in_played_order(std::move(score), input.as_written, file);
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
  try {
    take.tab = load_tab(opt.file, opt.input);
  } catch (const io::ParseError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return kExitBadInput;
  }
  if (opt.input.read.tempo_bpm > 0) take.tab.retime_to_bpm(opt.input.read.tempo_bpm);
  take.score = take.tab;
  frets_from_nut(take.score);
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

io::PickingTrack picking_track(const PerformedTake& take, PickingMode mode) {
  PickingOptions po;
  po.mode = mode;
  po.fps = take.fps;
  const PickingHand picker(take.score, take.board, take.hand, po);
  io::PickingTrack track;
  track.poses.resize(take.poses.size());
  RightHandFrame seen;
  track.forearm.resize(take.poses.size());
  for (std::size_t k = 0; k < track.poses.size(); ++k) {
    picker.frame(k, track.poses[k], &seen);
    track.forearm[k] = forearm_of(seen);
  }
  hold_plectrum(track, track.poses.back(), seen);
  std::fprintf(stderr, "picking hand: %s\n", picking_mode_name(picker.mode()));
  return track;
}

io::ForearmFrame forearm_of(const RightHandFrame& seen) {
  return {to_picking_frame(seen.forearm_elbow), to_picking_frame(seen.forearm_contact)};
}

void hold_plectrum(io::PickingTrack& track, const Pose& pose, const RightHandFrame& seen) {
  track.plectrum = seen.has_plectrum;
  if (!track.plectrum) return;
  track.plectrum_grip = in_picking_wrist_frame(pose, seen.plectrum_grip);
  track.plectrum_tip = in_picking_wrist_frame(pose, seen.plectrum_tip);
}

} // namespace frethand::cli
