// `frethand scales --out DIR [--bpm N]`: writes the paper's Table 4 evaluation scales (E, G, B,
// Eb, Gb, Bb major; two octaves up and down, eighth notes, fretted notes only) as MusicXML TAB
// files DIR/<key>_major.musicxml. The committed examples/tabs/scales/ files are its output at
// the default 100 BPM.
#include "command.hpp"

#include <frethand/data/repertoire.hpp>
#include <frethand/io/tab_writer.hpp>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace {

constexpr const char* kUsage = "usage: frethand scales --out DIR [--bpm N]   (default 100 BPM)\n";

int run_scales(const frethand::cli::Args& args) {
  using namespace frethand;
  using namespace frethand::cli;
  std::string dir;
  double bpm = 100;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--help" || args[i] == "-h") {
      std::fputs(kUsage, stdout);
      return kExitOk;
    } else if (args[i] == "--out" && i + 1 < args.size()) {
      dir = args[++i];
    } else if (args[i] == "--bpm" && i + 1 < args.size()) {
      char* end = nullptr;
      bpm = std::strtod(args[++i].c_str(), &end);
      if (!end || *end || !(bpm >= 20 && bpm <= 400)) {
        std::fputs("frethand scales: --bpm must be 20..400\n", stderr);
        return kExitUsage;
      }
    } else {
      std::fprintf(stderr, "frethand scales: bad argument '%s'\n%s", args[i].c_str(), kUsage);
      return kExitUsage;
    }
  }
  if (dir.empty()) {
    std::fputs(kUsage, stderr);
    return kExitUsage;
  }
  std::filesystem::create_directories(dir);
  for (int key : repertoire::kTable4Keys) {
    const std::string name = std::string(repertoire::kKeyNames[key]) + "_major";
    io::TabWriteOptions opt;
    opt.title = std::string(repertoire::kKeyNames[key]) + " major scale";
    opt.key_fifths = repertoire::kKeyFifths[key];
    const std::string path = (std::filesystem::path(dir) / (name + ".musicxml")).string();
    std::ofstream out(path);
    out << io::write_musicxml_tab(repertoire::table4_scale(key, bpm), opt);
    if (!out) {
      std::fprintf(stderr, "frethand scales: cannot write %s\n", path.c_str());
      return kExitBadInput;
    }
    std::printf("%s\n", path.c_str());
  }
  return kExitOk;
}

} // namespace

FRETHAND_COMMAND(scales, "write the paper's Table 4 scales (E G B Eb Gb Bb major) as MusicXML tab",
                 run_scales);
