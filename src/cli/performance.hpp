// What `frethand play` and `frethand eval` share: their options, reading the tab and running a
// performer over it.
#pragma once

#include "command.hpp"

#include <frethand/core/fretboard.hpp>
#include <frethand/core/hand.hpp>
#include <frethand/io/export.hpp>
#include <frethand/io/reader.hpp>
#include <frethand/nn/model.hpp>
#include <frethand/perform/picking.hpp>
#include <frethand/perform/synthesizer.hpp>
#include <frethand/plan/score.hpp>
#include <frethand/plan/string_assignment.hpp>

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace frethand::cli {

// How notes get strings and frets when the file has only pitches (string_assignment.hpp):
// --tuning, --capo and --reassign.
struct PlacementOptions {
  std::vector<int> tuning; // string 1 first; empty: the file's
  std::optional<int> capo; // empty: the file's
  bool reassign = false;   // also the notes that have a tab
};

// How every command that reads a tab reads it: --track, --tempo, --as-written and the
// placement options.
struct TabInput {
  io::ReadOptions read;    // track, tempo_bpm (> 0: the tempo of tempo-less formats)
  bool as_written = false; // each bar once, in written order (no repeats, endings or jumps)
  PlacementOptions placement;
};

// Usage text of --tuning, --capo and --reassign.
extern const char* const kPlacementUsage;

// When args[i] is one of TabInput's options: reads it and its value into `input`, advances i
// past them and returns true, with rc = kExitOk, or kExitUsage after printing what is wrong.
// Otherwise returns false.
bool parse_tab_input_option(const Args& args, std::size_t& i, const char* command, TabInput& input,
                            int& rc);

// A command's own options beside TabInput's: reads args[i] (advancing i past its value) and
// returns kExitOk, or kExitUsage after printing what is wrong, or kNotOwnOption.
inline constexpr int kNotOwnOption = -1;
using OwnOption = std::function<int(const Args& args, std::size_t& i)>;

// Parses the arguments of a command that reads one tab: FILE, TabInput's options, the command's
// own options and --help (sets `help`; the caller prints its usage). Returns kExitOk, or the
// exit code after printing the problem (an unknown argument, no FILE).
int parse_tab_command(const Args& args, const char* command, std::string& file, TabInput& input,
                      const OwnOption& own, bool& help);

struct PerformOptions {
  std::string file;
  std::string output; // play only
  std::string performer = "neural";
  std::string model;            // neural: model file; empty = the shipped Baseline
  bool ik = true;               // neural: IK refinement (paper §5.5)
  double wrist_smoothing = 3.0; // neural: SynthesizerOptions::wrist_smoothing
  nn::WeightStorage weights = nn::WeightStorage::f32; // neural: --weights, ModelOptions::weights
  double fps = 60;
  std::uint64_t seed = 1; // procedural: ProceduralOptions::seed
  bool json = false;      // eval only
  // The picking hand (perform/picking.hpp): eval measures its plucks, play, view, render and live
  // show it unless --hands left.
  PickingMode picking = PickingMode::automatic;
  bool both_hands = true; // play, view, render, live: --hands both (default) or left
  TabInput input;
};

// Usage text of the shared options, for the subcommands' --help.
extern const char* const kPerformOptionsUsage;

// Parses args into opt. Returns kExitOk, or the exit code after printing the problem; `help` is
// set when --help was asked for (the caller prints its usage).
int parse_perform_options(const Args& args, const char* command, PerformOptions& opt, bool& help);

struct PerformedTake {
  Score score; // frets from the nut, as the hand presses them (frets_from_nut)
  Score tab;   // the same notes as the file writes them, frets from the capo (the viewer's tab)
  Fretboard board;
  HandSkeleton hand;
  std::vector<Pose> poses;
  double fps = 60;
};

// Reads the tab (throws io::ParseError); the reader's warnings go to stderr as
// "FILE: warning: ...".
Score read_tab(const std::string& file, io::ReadOptions options);

// The score as played (played_order.hpp), or as written when `as_written`; the unrolling's
// warnings go to stderr as "FILE: warning: bar N: ...".
Score in_played_order(Score score, bool as_written, const std::string& file);

// Reads the tab (read_tab), places the notes that need a string and fret (assign_strings: the
// notes without a tab; with --tuning, --capo or --reassign also tabbed ones, as
// StringAssignmentOptions says; each dropped note a warning on stderr), then unrolls it
// (in_played_order). Throws io::ParseError.
Score load_tab(const std::string& file, const TabInput& input);

// Reads the tab (load_tab) and performs it. Returns kExitOk or kExitBadInput (message printed).
int perform(const PerformOptions& opt, PerformedTake& take);

// The synthesizer's options from --fps, --no-ik and --wrist-smoothing.
SynthesizerOptions synthesizer_options(const PerformOptions& opt);

// The model file of --model, the shipped Baseline where `path` is empty (then set to its path),
// its weights kept as `weights` says; an error after printing "PATH: reason" on stderr.
nn::Result<Model> load_model(std::string& path, nn::WeightStorage weights = nn::WeightStorage::f32);

// The picking hand over the take's frames (as many as the fretting hand's) for the two-hand
// exports, with its plectrum's place in the wrist frame; says on stderr which mode it plays.
io::PickingTrack picking_track(const PerformedTake& take, PickingMode mode);

// The plectrum of a picking hand into `track` from one frame (its pose and what the metric read
// of it): none in fingers mode; else its grip and tip, constant in the wrist's frame.
void hold_plectrum(io::PickingTrack& track, const Pose& pose, const RightHandFrame& seen);
// The forearm the picking hand placed in a frame, in the exports' picking frame.
io::ForearmFrame forearm_of(const RightHandFrame& seen);

} // namespace frethand::cli
