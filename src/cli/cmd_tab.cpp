// `frethand tab FILE -o OUT.{musicxml,xml,atex,alphatex,txt}`: the tablature of a file as
// MusicXML with a TAB staff, alphaTex or ASCII tab (io/tab_writer.hpp): the file's own tab, or
// for notes with only a pitch the strings and frets the string assignment gives them.
#include "command.hpp"
#include "performance.hpp"

#include <frethand/io/tab_writer.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

namespace {

constexpr const char* kUsage =
    "usage: frethand tab FILE -o OUT.{musicxml,xml,atex,alphatex,txt} [options]\n"
    "  FILE          any file `frethand notes` reads\n"
    "  -o OUT        .musicxml/.xml: MusicXML with a TAB staff; .atex/.alphatex: alphaTex;\n"
    "                .txt: ASCII tab (one column a sixteenth note, docs/ascii_tab.md)\n"
    "  --title TEXT  the title written (default: FILE's name)\n"
    "  --track N     only track N (0-based); default: all stringed tracks (ASCII tab: the first)\n"
    "  --tempo BPM   tempo for files that carry none (ASCII tab)\n"
    "  --as-written  each bar once, in written order (default: as played, through repeats,\n"
    "                alternate endings, D.C./D.S./Coda/Fine; repeat marks are not written)\n";

bool ends_with(const std::string& s, const char* ext) {
  const std::string e(ext);
  return s.size() >= e.size() && s.compare(s.size() - e.size(), e.size(), e) == 0;
}

int run_tab(const frethand::cli::Args& args) {
  using namespace frethand::cli;
  TabInput input;
  frethand::io::TabWriteOptions write;
  std::string file, output, title;
  bool help = false;
  const auto own = [&](const Args& all, std::size_t& i) {
    if ((all[i] != "-o" && all[i] != "--title") || i + 1 >= all.size()) return kNotOwnOption;
    (all[i] == "-o" ? output : title) = all[i + 1];
    ++i;
    return kExitOk;
  };
  if (const int rc = parse_tab_command(args, "tab", file, input, own, help);
      rc != kExitOk || help) {
    if (help) std::printf("%s%s", kUsage, kPlacementUsage);
    return rc;
  }
  const bool musicxml = ends_with(output, ".musicxml") || ends_with(output, ".xml");
  const bool alphatex = ends_with(output, ".atex") || ends_with(output, ".alphatex");
  const bool ascii = ends_with(output, ".txt");
  if (!(musicxml || alphatex || ascii)) {
    std::fputs("frethand tab: -o OUT.{musicxml,xml,atex,alphatex,txt} is required\n", stderr);
    return kExitUsage;
  }
  write.title = title.empty() ? std::filesystem::path(file).stem().string() : title;
  frethand::Score score;
  try {
    score = load_tab(file, input);
  } catch (const frethand::io::ParseError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return kExitBadInput;
  }
  std::string text;
  frethand::io::TabWriteWarnings warnings;
  try {
    text = musicxml   ? frethand::io::write_musicxml_tab(score, write, &warnings)
           : alphatex ? frethand::io::write_alphatex(score, write, &warnings)
                      : frethand::io::write_ascii_tab(score, write, &warnings);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "%s: %s\n", file.c_str(), e.what());
    return kExitBadInput;
  }
  for (const std::string& w : warnings)
    std::fprintf(stderr, "%s: warning: %s\n", output.c_str(), w.c_str());
  std::ofstream out(output, std::ios::binary);
  out << text;
  out.close();
  if (!out) {
    std::fprintf(stderr, "frethand tab: cannot write %s\n", output.c_str());
    return kExitBadInput;
  }
  std::fprintf(stderr, "wrote %s: %zu notes\n", output.c_str(), score.notes.size());
  return kExitOk;
}

} // namespace

FRETHAND_COMMAND(tab, "write the tablature (-o OUT.musicxml|.atex|.txt), placing pitch-only notes",
                 run_tab);
