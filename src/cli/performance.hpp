// What `frethand play` and `frethand eval` share: their options, reading the tab and running a
// performer over it.
#pragma once

#include "command.hpp"

#include <frethand/core/fretboard.hpp>
#include <frethand/core/hand.hpp>
#include <frethand/io/reader.hpp>
#include <frethand/plan/score.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace frethand::cli {

struct PerformOptions {
  std::string file;
  std::string output; // play only
  std::string performer = "neural";
  std::string model;    // neural: model file; empty = the shipped Baseline
  bool ik = true;       // neural: IK refinement (paper §5.5)
  double tempo_bpm = 0; // > 0: overrides the tempo of tempo-less formats (ASCII tab)
  double fps = 60;
  int track = -1;
  std::uint64_t seed = 1;  // procedural: ProceduralOptions::seed
  bool as_written = false; // each bar once, in written order (no repeats, endings or jumps)
  bool json = false;       // eval only
};

// Usage text of the shared options, for the subcommands' --help.
extern const char* const kPerformOptionsUsage;

// Parses args into opt. Returns kExitOk, or the exit code after printing the problem; `help` is
// set when --help was asked for (the caller prints its usage).
int parse_perform_options(const Args& args, const char* command, PerformOptions& opt, bool& help);

struct PerformedTake {
  Score score;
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

// Reads the tab and performs it. Returns kExitOk or kExitBadInput (message printed).
int perform(const PerformOptions& opt, PerformedTake& take);

} // namespace frethand::cli
