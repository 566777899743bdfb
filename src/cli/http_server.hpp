// The viewer's HTTP server (`frethand view`, `frethand live --view`): a small static
// HTTP/1.0-style server of our own on 127.0.0.1 for two folders, and routes a caller serves
// itself (a stream of Server-Sent Events that stays open).
#pragma once

#include <csignal>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>

namespace frethand::cli {

// Serves two folders: /data/... from `data`, everything else from `site` (/ = index.html).
// One request per connection, GET and HEAD only, nothing outside the two folders; a GET of a
// path given to stream() is answered with a text/event-stream header and its client socket is
// handed to the route, which owns it from then on (and closes it).
class StaticServer {
public:
  StaticServer(std::filesystem::path site, std::filesystem::path data)
      : site_(std::move(site)), data_(std::move(data)) {}
  ~StaticServer();
  StaticServer(const StaticServer&) = delete;
  StaticServer& operator=(const StaticServer&) = delete;

  // Binds 127.0.0.1:port (0 = any free port). Returns the bound port, or -1 (errno set).
  int listen(int port);
  // The route of a Server-Sent Events stream at `path`.
  void stream(const std::string& path, std::function<void(int client)> take) {
    streams_[path] = std::move(take);
  }
  // Answers the requests that come within timeout_ms (one poll of the socket).
  void serve_once(int timeout_ms);
  // Answers requests until `stop` is set.
  void serve(const volatile std::sig_atomic_t& stop) {
    while (!stop) serve_once(200); // timeout or EINTR: look at stop again
  }

private:
  // Answers one request; true when a stream route took the client.
  bool handle(int client);
  std::optional<std::filesystem::path> resolve(const std::string& path) const;

  std::filesystem::path site_, data_;
  std::map<std::string, std::function<void(int)>> streams_;
  int fd_ = -1;
};

// Ctrl-C and SIGTERM set the flag stop_signalled() returns instead of ending the process (no
// SA_RESTART: a blocked poll() returns at once), so that a server stops cleanly.
void stop_on_signals();
const volatile std::sig_atomic_t& stop_signalled();

// Sends all of `data` on a socket; false when the client went away.
bool send_all(int client, const char* data, std::size_t size);

} // namespace frethand::cli
