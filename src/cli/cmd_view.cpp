// `frethand view FILE [options]`: performs the tab, writes the animation and serves the browser
// viewer (src/viewer) on 127.0.0.1 with the small static server of http_server.hpp, printing
// the URL. Ctrl-C (or SIGTERM) stops it and removes the written files.
#include "http_server.hpp"
#include "viewer_data.hpp"

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <string>

namespace {

using frethand::cli::Args;

constexpr int kDefaultPort = 8631;

int run_view(const Args& args) {
  using namespace frethand::cli;
  std::map<std::string, std::string> own{{"--port", ""}};
  ViewerRequest request;
  bool help = false;
  if (const int rc = parse_viewer_options(args, "view", own, request, help);
      rc != kExitOk || help) {
    if (help)
      std::printf("usage: frethand view FILE [options]\n%s%s%s"
                  "  --port N           port on 127.0.0.1 (default %d, else any free one; 0 = "
                  "any)\n",
                  kPerformOptionsUsage, kPlacementUsage, kViewerOptionsUsage, kDefaultPort);
    return rc;
  }
  int port = kDefaultPort;
  if (!own["--port"].empty()) {
    char* end = nullptr;
    const long p = std::strtol(own["--port"].c_str(), &end, 10);
    if (*end != '\0' || p < 0 || p > 65535) {
      std::fputs("frethand view: --port must be 0..65535\n", stderr);
      return kExitUsage;
    }
    port = static_cast<int>(p);
  }
  const std::filesystem::path site = find_viewer(request, "view");
  if (site.empty()) return kExitBadInput;

  try {
    ViewerData data("frethand-view-");
    if (const int rc = write_viewer_data(request, data); rc != kExitOk) return rc;
    StaticServer server(site, data.dir.path());
    int bound = server.listen(port);
    if (bound < 0 && errno == EADDRINUSE && own["--port"].empty()) bound = server.listen(0);
    if (bound < 0) {
      std::fprintf(stderr, "frethand view: cannot listen on 127.0.0.1:%d: %s\n", port,
                   std::strerror(errno));
      return kExitBadInput;
    }
    stop_on_signals();
    std::printf("http://127.0.0.1:%d/?%s\n", bound, data.query.c_str());
    std::fflush(stdout);
    std::fprintf(stderr, "frethand view: serving %.2f s of animation; Ctrl-C stops\n",
                 data.duration);
    server.serve(stop_signalled());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "frethand view: %s\n", e.what());
    return kExitBadInput;
  }
  return kExitOk;
}

} // namespace

FRETHAND_COMMAND(view, "perform a tab and serve the browser viewer on 127.0.0.1", run_view);
