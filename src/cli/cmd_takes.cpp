// `frethand takes --out DIR [--scale S] [--seed N] [--kind K] [--split S] [--max-takes N]
// [--variants LIST | --no-augment] [--no-capture]`: the synthetic training data set
// (include/frethand/data/take_file.hpp, docs/take_format.md): every repertoire take performed,
// captured with noise and cleaned up (paper §4.2) unless --no-capture, augmented (§5.1),
// labelled, one directory per take variant under DIR/<split>/, and DIR/index.json. --split and
// --no-capture let a trainer draw fresh training rounds (new seeds) cheaply.
#include "command.hpp"

#include <frethand/data/take_file.hpp>
#include <frethand/io/notes_json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

namespace {

constexpr const char* kUsage =
    "usage: frethand takes --out DIR [--scale S] [--seed N] [--kind K] [--split S]\n"
    "                      [--max-takes N] [--variants LIST | --no-augment] [--no-capture]\n"
    "  --out DIR        where to write (DIR/{train,validation,test}/<take>/, DIR/index.json)\n"
    "  --scale S        repertoire size: takes per kind and their length (default 1; 0 < S <= "
    "100)\n"
    "  --seed N         seeds the repertoire, the capture noise and the augmentation (default 1)\n"
    "  --kind K         only takes of kind K (scale, spider, finger_pairs, random, two_note,\n"
    "                   chords, arpeggio, strummed, melody, legato)\n"
    "  --split S        only takes of split S (train, validation or test)\n"
    "  --max-takes N    only the first N repertoire takes (quick checks)\n"
    "  --variants LIST  comma list of original, speed, reverse, speed+reverse (default all four)\n"
    "  --no-augment     only the original of each take (--variants original)\n"
    "  --no-capture     no capture noise and no clean-up: the performer at 60 fps is the data\n";

// `--variants LIST`: a comma list of variant names, each once, at least one.
bool variant_list(const std::string& list, std::vector<std::string>& out) {
  std::vector<std::string> names;
  std::size_t from = 0;
  while (true) {
    const std::size_t comma = list.find(',', from);
    const std::string name = list.substr(from, comma - from);
    if (!frethand::takes::is_variant_name(name) ||
        std::find(names.begin(), names.end(), name) != names.end())
      return false;
    names.push_back(name);
    if (comma == std::string::npos) break;
    from = comma + 1;
  }
  out = names;
  return true;
}

int run_takes(const frethand::cli::Args& args) {
  using namespace frethand;
  using namespace frethand::cli;
  std::string out_dir;
  repertoire::RepertoireOptions rep;
  takes::PipelineOptions pipe;
  double max_takes = -1;
  std::string kind, split;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    double v = 0;
    const bool has_value = i + 1 < args.size();
    if (a == "--help" || a == "-h") {
      std::fputs(kUsage, stdout);
      return kExitOk;
    } else if (a == "--out" && has_value) {
      out_dir = args[++i];
    } else if (a == "--scale" && has_value && parse_number(args[i + 1], v) && v > 0 && v <= 100) {
      rep.scale = v;
      ++i;
    } else if (a == "--seed" && has_value && parse_number(args[i + 1], v) && v >= 0 && v < 9e15 &&
               v == static_cast<double>(static_cast<std::uint64_t>(v))) {
      rep.seed = static_cast<std::uint64_t>(v);
      ++i;
    } else if (a == "--max-takes" && has_value && parse_number(args[i + 1], v) && v >= 1 &&
               v == static_cast<int>(v)) {
      max_takes = v;
      ++i;
    } else if (a == "--kind" && has_value) {
      kind = args[++i];
    } else if (a == "--split" && has_value &&
               (args[i + 1] == "train" || args[i + 1] == "validation" || args[i + 1] == "test")) {
      split = args[++i];
    } else if (a == "--variants" && has_value && variant_list(args[i + 1], pipe.variants)) {
      ++i;
    } else if (a == "--no-augment") {
      pipe.variants = {"original"};
    } else if (a == "--no-capture") {
      pipe.capture = false;
    } else {
      std::fprintf(stderr, "frethand takes: bad argument '%s'\n%s", a.c_str(), kUsage);
      return kExitUsage;
    }
  }
  if (out_dir.empty()) {
    std::fputs(kUsage, stderr);
    return kExitUsage;
  }
  const Fretboard board;
  const HandSkeleton hand = HandSkeleton::from_hand_length();
  std::vector<repertoire::TakeSpec> specs = repertoire::build_repertoire(rep);
  if (!kind.empty() || !split.empty()) {
    std::vector<repertoire::TakeSpec> keep;
    for (repertoire::TakeSpec& s : specs)
      if ((kind.empty() || s.kind == kind) &&
          (split.empty() || repertoire::split_name(s.split) == split))
        keep.push_back(std::move(s));
    if (keep.empty()) {
      std::fprintf(stderr, "frethand takes: no takes of kind '%s' in split '%s'\n",
                   kind.empty() ? "any" : kind.c_str(), split.empty() ? "any" : split.c_str());
      return kExitUsage;
    }
    specs = std::move(keep);
  }
  if (max_takes > 0 && specs.size() > static_cast<std::size_t>(max_takes))
    specs.resize(static_cast<std::size_t>(max_takes));

  const auto start = std::chrono::steady_clock::now();
  std::string index = "{\n  \"format\": \"frethand-takes\",\n  \"version\": " +
                      std::to_string(takes::kFormatVersion) +
                      ",\n  \"seed\": " + std::to_string(rep.seed) +
                      ",\n  \"scale\": " + takes::json_number(rep.scale) + ",\n  \"takes\": [";
  std::size_t frames[3] = {0, 0, 0}, variants = 0;
  cleanup::ContactScore contacts;
  try {
    for (std::size_t i = 0; i < specs.size(); ++i) {
      const repertoire::TakeSpec& spec = specs[i];
      const std::vector<takes::TakeRecord> records =
          takes::make_take_variants(spec, board, hand, pipe);
      const std::filesystem::path dir =
          std::filesystem::path(out_dir) / repertoire::split_name(spec.split);
      std::size_t take_frames = 0;
      double label_f1 = 0;
      for (const takes::TakeRecord& r : records) {
        const takes::TakeArrays a = takes::write_take(dir, r, board, hand, pipe.cleanup);
        // The score as every tab-reading command reads it (exact times, fingers, techniques), so
        // a take can be performed and evaluated like any song: `frethand eval
        // .../score.notes.json`.
        std::ofstream score_file(dir / r.name / "score.notes.json");
        score_file << io::notes_json(r.score) << '\n';
        if (!score_file)
          throw std::runtime_error("cannot write " + (dir / r.name).string() + "/score.notes.json");
        take_frames += a.frames;
        frames[static_cast<int>(spec.split)] += a.frames;
        if (&r == &records.front()) label_f1 = a.label_accuracy.f1();
        index += std::string(variants++ ? "," : "") + "\n    {\"name\": \"" + r.name +
                 "\", \"split\": \"" + repertoire::split_name(r.split) + "\", \"path\": \"" +
                 repertoire::split_name(r.split) + "/" + r.name + "\", \"kind\": \"" + r.kind +
                 "\", \"augmentation\": \"" + r.augmentation +
                 "\", \"frames\": " + std::to_string(a.frames) + "}";
      }
      contacts += records.front().contact_score;
      const double elapsed =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      char cleanup[48] = "no capture";
      if (pipe.capture)
        std::snprintf(cleanup, sizeof cleanup, "contacts P %.3f R %.3f",
                      records.front().contact_score.precision(),
                      records.front().contact_score.recall());
      std::fprintf(
          stderr, "[%3zu/%3zu] %-40s %-10s %zu variants %7zu frames  %s  labels F1 %.3f  %6.1f s\n",
          i + 1, specs.size(), spec.name.c_str(), repertoire::split_name(spec.split),
          records.size(), take_frames, cleanup, label_f1, elapsed);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "frethand takes: %s\n", e.what());
    return kExitBadInput;
  }
  index += "\n  ],\n  \"frames\": {\"train\": " + std::to_string(frames[0]) +
           ", \"validation\": " + std::to_string(frames[1]) +
           ", \"test\": " + std::to_string(frames[2]) + "}\n}\n";
  std::ofstream out(std::filesystem::path(out_dir) / "index.json");
  out << index;
  if (!out) {
    std::fprintf(stderr, "frethand takes: cannot write %s/index.json\n", out_dir.c_str());
    return kExitBadInput;
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::fprintf(stderr,
               "wrote %zu take variants to %s: %zu train, %zu validation, %zu test frames at "
               "60 fps in %.1f s",
               variants, out_dir.c_str(), frames[0], frames[1], frames[2], seconds);
  if (pipe.capture)
    std::fprintf(stderr, "; contact detection P %.4f R %.4f (frames P %.4f R %.4f)",
                 contacts.precision(), contacts.recall(), contacts.frame_precision(),
                 contacts.frame_recall());
  std::fputc('\n', stderr);
  return kExitOk;
}

} // namespace

FRETHAND_COMMAND(takes, "write the synthetic training takes (perform, capture noise, clean-up)",
                 run_takes);
