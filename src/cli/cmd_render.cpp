// `frethand render FILE --at SECONDS[,SECONDS...] -o DIR [options]`: one PNG per time, taken
// from the browser viewer in headless Debian chromium (src/viewer/render.mjs, driven by
// playwright-core; nothing is downloaded and no port is opened).
#include "viewer_data.hpp"

#include <spawn.h>
#include <sys/wait.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

extern char** environ;

namespace {

using frethand::cli::Args;

// "1.0,2.5" -> {1.0, 2.5}; false for an empty list or anything but finite numbers >= 0.
bool parse_times(const std::string& text, std::vector<double>& out) {
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t end = std::min(text.find(',', start), text.size());
    const std::string item = text.substr(start, end - start);
    char* stop = nullptr;
    const double t = std::strtod(item.c_str(), &stop);
    if (item.empty() || *stop != '\0' || !std::isfinite(t) || t < 0) return false;
    out.push_back(t);
    start = end + 1;
  }
  return !out.empty();
}

// Runs argv (argv[0] looked up on PATH) and returns its exit status, or -1 if it did not start.
int run_process(const std::vector<std::string>& argv) {
  std::vector<char*> c_argv;
  for (const std::string& a : argv) c_argv.push_back(const_cast<char*>(a.c_str()));
  c_argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawnp(&pid, c_argv[0], nullptr, nullptr, c_argv.data(), environ) != 0) return -1;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return -1;
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

int run_render(const Args& args) {
  using namespace frethand::cli;
  std::map<std::string, std::string> own{
      {"--at", ""}, {"--size", "1280x720"}, {"--camera", "player"}};
  ViewerRequest request;
  bool help = false;
  if (const int rc = parse_viewer_options(args, "render", own, request, help);
      rc != kExitOk || help) {
    if (help)
      std::printf("usage: frethand render FILE --at SECONDS[,SECONDS...] -o DIR [options]\n%s%s%s"
                  "  --size WxH         image size in pixels (default 1280x720, at least 640x360)\n"
                  "  --camera VIEW      player (default: the guitarist's look down at the neck),\n"
                  "                     audience (from the front) or guitar (from the front, both\n"
                  "                     hands in the picture)\n",
                  kPerformOptionsUsage, kPlacementUsage, kViewerOptionsUsage);
    return rc;
  }
  std::vector<double> times;
  if (!parse_times(own["--at"], times)) {
    std::fputs("frethand render: --at takes seconds >= 0, comma-separated (--at 1.0,2.5)\n",
               stderr);
    return kExitUsage;
  }
  int width = 0, height = 0;
  char tail = 0;
  if (std::sscanf(own["--size"].c_str(), "%dx%d%c", &width, &height, &tail) != 2 || width < 640 ||
      height < 360 || width > 7680 || height > 4320) {
    std::fputs("frethand render: --size must be WxH, 640x360 to 7680x4320\n", stderr);
    return kExitUsage;
  }
  const std::string camera = own["--camera"];
  if (camera != "player" && camera != "audience" && camera != "guitar") {
    std::fputs("frethand render: --camera takes player, audience or guitar\n", stderr);
    return kExitUsage;
  }
  const std::string out_dir = request.perform.output;
  if (out_dir.empty()) {
    std::fputs("frethand render: -o DIR is required (the folder for the PNGs)\n", stderr);
    return kExitUsage;
  }
  // The same browser render.mjs launches (browser.mjs): Debian's chromium, never a download.
  const char* chromium_override = std::getenv("FRETHAND_CHROMIUM");
  const std::filesystem::path chromium =
      chromium_override ? chromium_override : "/usr/bin/chromium";
  if (std::error_code ec; !std::filesystem::exists(chromium, ec)) {
    std::fprintf(stderr,
                 "frethand render: no browser at %s: install Debian's chromium "
                 "(sudo apt-get install chromium fonts-liberation) or set FRETHAND_CHROMIUM\n",
                 chromium.string().c_str());
    return kExitBadInput;
  }

  const std::filesystem::path site = find_viewer(request, "render");
  if (site.empty()) return kExitBadInput;
  const std::filesystem::path script = std::filesystem::path(FRETHAND_VIEWER_SOURCE) / "render.mjs";
  std::error_code ec;
  if (!std::filesystem::is_directory(
          std::filesystem::path(FRETHAND_VIEWER_SOURCE) / "node_modules" / "playwright-core", ec)) {
    std::fprintf(stderr, "frethand render: playwright-core is not installed (npm ci in %s)\n",
                 FRETHAND_VIEWER_SOURCE);
    return kExitBadInput;
  }

  std::string at;
  for (double t : times) at += (at.empty() ? "" : ",") + std::to_string(t);
  try {
    ViewerData data("frethand-render-");
    if (const int rc = write_viewer_data(request, data); rc != kExitOk) return rc;
    for (double t : times)
      if (t > data.duration)
        std::fprintf(stderr,
                     "frethand render: warning: %g s is past the end (%.2f s); the last "
                     "frame is shown\n",
                     t, data.duration);
    const std::string prefix = std::filesystem::path(request.perform.file).stem().string();
    const int rc = run_process(
        {"node", script.string(), "--viewer", site.string(), "--data", data.dir.path().string(),
         "--query", data.query + "&camera=" + camera, "--at", at, "--out", out_dir, "--prefix",
         prefix, "--width", std::to_string(width), "--height", std::to_string(height)});
    if (rc != 0) {
      std::fprintf(stderr, "frethand render: %s\n",
                   rc < 0 ? "cannot start node (apt-get install nodejs)"
                          : "the browser render failed (see above)");
      return kExitBadInput;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "frethand render: %s\n", e.what());
    return kExitBadInput;
  }
  return kExitOk;
}

} // namespace

FRETHAND_COMMAND(render, "perform a tab and write PNG frames (--at SECONDS,... -o DIR)",
                 run_render);
