// `frethand live --view`: the browser viewer on 127.0.0.1 drawing the frames as the synthesizer
// computes them. The server (http_server.hpp) runs on a thread of its own and serves the viewer,
// a one-frame glTF of the hands (data/live.glb, the bones the page moves) and /stream, a
// Server-Sent Events stream: first the joints' glTF node names (event "joints": the fretting
// hand's, then the picking hand's when it plays), then one event per frame with the time, the
// wrist's translation ("right_wrist": the picking hand's), every joint's local rotation in the
// engine frame in the names' order (what the glTF animation would key: engine_skeleton.hpp) and
// the goal frets. The frame loop publishes into fixed slots without allocating; a page that
// connects late gets the latest kSlots frames first.
#pragma once

#include "http_server.hpp"
#include "viewer_data.hpp"

#include <frethand/core/engine_skeleton.hpp>
#include <frethand/io/export.hpp>
#include <frethand/perform/synthesizer.hpp>

#include <array>
#include <atomic>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace frethand::cli {

class LiveView {
public:
  LiveView(const HandSkeleton& hand, double fps);
  ~LiveView();
  LiveView(const LiveView&) = delete;
  LiveView& operator=(const LiveView&) = delete;

  // Writes the hands' glTF (the fretting hand in `initial` pose on `board`; with `picking`, its
  // plectrum, the picking hand in `right`), binds 127.0.0.1:port (0: any free one) and starts
  // serving `site` (the built viewer). The page's URL, or "" after printing why.
  std::string start(const std::filesystem::path& site, int port, const Pose& initial,
                    const Fretboard& board, const io::PickingTrack* picking = nullptr,
                    const Pose& right = {});
  // Frame f (and the picking hand's pose `right` when start had a picking hand) to every page:
  // no allocation, no system call (the server's thread sends it).
  void publish(const SynthFrame& f, const Pose* right = nullptr);

private:
  static constexpr std::size_t kSlots = 512, kSlotBytes = 4096;
  struct Client {
    int fd;
    std::uint64_t next; // the next frame it gets
  };
  void serve();          // the server's thread
  void take(int client); // the /stream route

  HandSkeleton hand_;
  double fps_;
  std::array<Vec3, kJointCount> offsets_, picking_offsets_;
  TempDir dir_;
  std::optional<StaticServer> server_;
  std::mutex mutex_; // guards the slots and published_
  std::vector<std::array<char, kSlotBytes>> slots_;
  std::vector<std::size_t> length_;
  std::uint64_t published_ = 0;
  std::vector<Client> clients_; // the server's thread only
  std::string joints_event_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

} // namespace frethand::cli
