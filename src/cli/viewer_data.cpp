#include "viewer_data.hpp"

#include <frethand/io/export.hpp>
#include <frethand/io/notes_json.hpp>

#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstdlib> // mkdtemp (POSIX)
#include <fstream>
#include <stdexcept>
#include <string_view>
#include <system_error>

namespace frethand::cli {

const char* const kViewerOptionsUsage =
    "  --compare WHAT     a second take side by side: procedural, neural, neural-no-ik (the same\n"
    "                     tab by another performer) or a .glb written by `frethand play`\n"
    "  --viewer DIR       the built viewer (default: this build's src/viewer bundle)\n";

int parse_viewer_options(const Args& args, const char* command,
                         std::map<std::string, std::string>& own, ViewerRequest& request,
                         bool& help) {
  own.emplace("--compare", "");
  own.emplace("--viewer", "");
  Args rest;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const auto it = own.find(args[i]);
    if (it == own.end()) {
      rest.push_back(args[i]);
    } else if (i + 1 < args.size()) {
      it->second = args[++i];
    } else {
      std::fprintf(stderr, "frethand %s: %s needs a value\n", command, args[i].c_str());
      return kExitUsage;
    }
  }
  request.compare = own["--compare"];
  request.viewer_dir = own["--viewer"];
  // A file to compare is a take written earlier; only .glb, which carries its buffers inside (a
  // .gltf's .bin would have to travel with it). Checked before any performing.
  const std::string& c = request.compare;
  std::error_code ec;
  if (!c.empty() && c != "procedural" && c != "neural" && c != "neural-no-ik" &&
      (std::filesystem::path(c).extension() != ".glb" ||
       !std::filesystem::is_regular_file(c, ec))) {
    std::fprintf(stderr,
                 "frethand %s: --compare %s: not procedural, neural, neural-no-ik or an existing "
                 ".glb file\n",
                 command, c.c_str());
    return kExitUsage;
  }
  return parse_perform_options(rest, command, request.perform, help);
}

std::filesystem::path find_viewer(const ViewerRequest& request, const char* command) {
  const std::filesystem::path dir = request.viewer_dir.empty()
                                        ? std::filesystem::path(FRETHAND_VIEWER_DIR)
                                        : std::filesystem::path(request.viewer_dir);
  std::error_code ec;
  if (std::filesystem::is_regular_file(dir / "index.html", ec) &&
      std::filesystem::is_regular_file(dir / "viewer.js", ec))
    return dir;
  std::fprintf(stderr,
               "frethand %s: no built viewer in %s (run `npm ci` in src/viewer, then build "
               "the frethand_viewer target)\n",
               command, dir.string().c_str());
  return {};
}

namespace {

// Text for the viewer's query string without escapes: letters, digits and "-._~," kept, a space
// as '+' (which URLSearchParams reads back as a space), anything else as '_'.
std::string query_safe(const std::string& s) {
  std::string out = s;
  for (char& ch : out)
    if (ch == ' ')
      ch = '+';
    else if (!std::isalnum(static_cast<unsigned char>(ch)) &&
             std::string_view("-._~,").find(ch) == std::string_view::npos)
      ch = '_';
  return out;
}

// The take's label in the viewer (query-safe).
std::string performer_label(const PerformOptions& opt) {
  if (opt.performer != "neural") return "procedural";
  return query_safe(opt.ik ? "neural with IK" : "neural, no IK");
}

// Performs opt and writes the take as a .glb; its duration (seconds) goes to duration.
int write_take(const PerformOptions& opt, const std::filesystem::path& glb, std::string* tab_json,
               double& duration) {
  PerformedTake take;
  if (const int rc = perform(opt, take); rc != kExitOk) return rc;
  try {
    io::PickingTrack picking;
    if (opt.both_hands) picking = picking_track(take, opt.picking);
    io::write_gltf(glb.string(), take.poses, take.fps, take.score, take.board, take.hand, {},
                   opt.both_hands ? &picking : nullptr);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", opt.file.c_str(), e.what());
    return kExitBadInput;
  }
  if (tab_json) *tab_json = io::notes_json(take.tab);
  duration = static_cast<double>(take.poses.size() - 1) / take.fps;
  return kExitOk;
}

bool write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.close();
  return static_cast<bool>(out);
}

} // namespace

int write_viewer_data(const ViewerRequest& request, ViewerData& data) {
  const PerformOptions& opt = request.perform;
  const std::filesystem::path& dir = data.dir.path();
  std::string& query = data.query;
  double& duration = data.duration;
  std::string tab;
  if (const int rc = write_take(opt, dir / "a.glb", &tab, duration); rc != kExitOk) return rc;
  if (!write_text(dir / "tab.json", tab)) {
    std::fprintf(stderr, "cannot write %s\n", (dir / "tab.json").string().c_str());
    return kExitBadInput;
  }
  const std::string title = std::filesystem::path(opt.file).filename().string();
  query =
      "a=data/a.glb&la=" + performer_label(opt) + "&tab=data/tab.json&title=" + query_safe(title);
  if (request.compare.empty()) return kExitOk;

  std::string label;
  const std::string& c = request.compare;
  if (c == "procedural" || c == "neural" || c == "neural-no-ik") {
    PerformOptions other = opt;
    other.performer = c == "procedural" ? "procedural" : "neural";
    other.ik = c != "neural-no-ik";
    double other_duration = 0;
    if (const int rc = write_take(other, dir / "b.glb", nullptr, other_duration); rc != kExitOk)
      return rc;
    label = performer_label(other);
  } else {
    const std::filesystem::path file(c); // checked by parse_viewer_options
    std::error_code ec;
    std::filesystem::copy_file(file, dir / "b.glb", ec);
    if (ec) {
      std::fprintf(stderr, "--compare %s: %s\n", c.c_str(), ec.message().c_str());
      return kExitBadInput;
    }
    label = file.filename().string();
  }
  query += "&b=data/b.glb&lb=" + query_safe(label);
  return kExitOk;
}

TempDir::TempDir(const char* prefix) {
  std::string pattern = (std::filesystem::temp_directory_path() / prefix).string() + "XXXXXX";
  if (!mkdtemp(pattern.data()))
    throw std::system_error(errno, std::generic_category(), "cannot create " + pattern);
  path_ = pattern;
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

} // namespace frethand::cli
