// `frethand play FILE [options] -o OUT.csv`: a tab in, an animation out.
#include "performance.hpp"

#include <frethand/io/export.hpp>

#include <cstdio>
#include <fstream>
#include <string>

namespace {

int run_play(const frethand::cli::Args& args) {
  using namespace frethand::cli;
  PerformOptions opt;
  bool help = false;
  if (const int rc = parse_perform_options(args, "play", opt, help); rc != kExitOk || help) {
    if (help)
      std::printf("usage: frethand play FILE [options] -o OUT.csv\n%s", kPerformOptionsUsage);
    return rc;
  }
  const auto ends_with = [&](const char* ext) {
    const std::string e(ext);
    return opt.output.size() >= e.size() &&
           opt.output.compare(opt.output.size() - e.size(), e.size(), e) == 0;
  };
  if (opt.output.empty() || !ends_with(".csv")) {
    std::fputs("frethand play: -o OUT.csv is required (formats: .csv)\n", stderr);
    return kExitUsage;
  }
  PerformedTake take;
  if (const int rc = perform(opt, take); rc != kExitOk) return rc;
  std::ofstream out(opt.output);
  frethand::io::write_csv(out, take.poses, take.fps, take.score, take.board, take.hand);
  out.close();
  if (!out) {
    std::fprintf(stderr, "frethand play: cannot write %s\n", opt.output.c_str());
    return kExitBadInput;
  }
  std::fprintf(stderr, "wrote %s: %zu frames at %g fps\n", opt.output.c_str(), take.poses.size(),
               take.fps);
  return kExitOk;
}

} // namespace

FRETHAND_COMMAND(play, "perform a tab and write the animation (-o OUT.csv)", run_play);
