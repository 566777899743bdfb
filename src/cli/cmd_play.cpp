// `frethand play FILE [options] -o OUT.{csv,bvh,gltf,glb}`: a tab in, an animation out: the
// fretting hand and (unless --hands left) the picking hand (perform/picking.hpp) with its plectrum
// in the same file.
#include "performance.hpp"

#include <frethand/core/engine_skeleton.hpp>
#include <frethand/io/export.hpp>

#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>

namespace {

int run_play(const frethand::cli::Args& all_args) {
  using namespace frethand::cli;
  // --skeleton is play's own option; the rest is shared with eval.
  frethand::io::AnimationExportOptions export_options;
  Args args;
  for (std::size_t i = 0; i < all_args.size(); ++i) {
    if (all_args[i] != "--skeleton") {
      args.push_back(all_args[i]);
    } else if (i + 1 >= all_args.size() ||
               !frethand::parse_skeleton_naming(all_args[++i], export_options.naming)) {
      std::fputs("frethand play: --skeleton takes frethand, unity, ue5 or mixamo\n", stderr);
      return kExitUsage;
    }
  }
  PerformOptions opt;
  bool help = false;
  if (const int rc = parse_perform_options(args, "play", opt, help); rc != kExitOk || help) {
    if (help)
      std::printf("usage: frethand play FILE [options] -o OUT.{csv,bvh,gltf,glb}\n%s%s"
                  "  --skeleton NAMES   joint names in .bvh/.gltf/.glb: frethand (default), "
                  "unity, ue5, mixamo\n",
                  kPerformOptionsUsage, kPlacementUsage);
    return rc;
  }
  const auto ends_with = [&](const char* ext) {
    const std::string e(ext);
    return opt.output.size() >= e.size() &&
           opt.output.compare(opt.output.size() - e.size(), e.size(), e) == 0;
  };
  const bool gltf = ends_with(".gltf") || ends_with(".glb");
  if (opt.output.empty() || !(gltf || ends_with(".csv") || ends_with(".bvh"))) {
    std::fputs("frethand play: -o OUT is required (formats: .csv, .bvh, .gltf, .glb)\n", stderr);
    return kExitUsage;
  }
  PerformedTake take;
  if (const int rc = perform(opt, take); rc != kExitOk) return rc;
  frethand::io::PickingTrack picking;
  if (opt.both_hands) picking = picking_track(take, opt.picking);
  const frethand::io::PickingTrack* right = opt.both_hands ? &picking : nullptr;
  bool written = true;
  try {
    if (gltf) {
      frethand::io::write_gltf(opt.output, take.poses, take.fps, take.score, take.board, take.hand,
                               export_options, right);
    } else {
      std::ofstream out(opt.output);
      if (ends_with(".bvh"))
        frethand::io::write_bvh(out, take.poses, take.fps, take.hand, export_options, right);
      else
        frethand::io::write_csv(out, take.poses, take.fps, take.score, take.board, take.hand,
                                right);
      out.close();
      written = static_cast<bool>(out);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "frethand play: %s\n", e.what());
    return kExitBadInput;
  }
  if (!written) {
    std::fprintf(stderr, "frethand play: cannot write %s\n", opt.output.c_str());
    return kExitBadInput;
  }
  std::fprintf(stderr, "wrote %s: %zu frames at %g fps\n", opt.output.c_str(), take.poses.size(),
               take.fps);
  return kExitOk;
}

} // namespace

FRETHAND_COMMAND(play, "perform a tab and write the animation (-o OUT.csv|.bvh|.gltf|.glb)",
                 run_play);
