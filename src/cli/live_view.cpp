// `frethand live --view` (live_view.hpp).
#include "live_view.hpp"

#include <frethand/io/export.hpp>

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>

namespace frethand::cli {

LiveView::LiveView(const HandSkeleton& hand, double fps)
    : hand_(hand), fps_(fps), offsets_(engine_bone_offsets(hand)),
      picking_offsets_(engine_bone_offsets(hand, HandSide::picking)), dir_("frethand-live-"),
      slots_(kSlots), length_(kSlots, 0) {}

LiveView::~LiveView() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  for (const Client& c : clients_) ::close(c.fd);
}

std::string LiveView::start(const std::filesystem::path& site, int port, const Pose& initial,
                            const Fretboard& board, const io::PickingTrack* picking,
                            const Pose& right) {
  joints_event_ = "event: joints\ndata: [";
  for (HandSide side : {HandSide::fretting, HandSide::picking}) {
    if (side == HandSide::picking && !picking) break;
    for (int j = 0; j < kJointCount; ++j)
      joints_event_ += std::string(joints_event_.back() == '[' ? "" : ",") + "\"" +
                       joint_name(j, SkeletonNaming::frethand, side) + "\"";
  }
  joints_event_ += "]\n\n";
  io::AnimationExportOptions options;
  options.gltf_markers = false; // the stream carries the goals
  io::PickingTrack one_frame;
  if (picking) {
    one_frame = *picking;
    one_frame.poses = {right};
  }
  try {
    io::write_gltf((dir_.path() / "live.glb").string(), {initial}, fps_, Score{}, board, hand_,
                   options, picking ? &one_frame : nullptr);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "frethand live: %s\n", e.what());
    return "";
  }
  server_.emplace(site, dir_.path());
  server_->stream("/stream", [this](int client) { take(client); });
  const int bound = server_->listen(port);
  if (bound < 0) {
    std::fprintf(stderr, "frethand live: cannot listen on 127.0.0.1:%d: %s\n", port,
                 std::strerror(errno));
    return "";
  }
  thread_ = std::thread([this] { serve(); });
  return "http://127.0.0.1:" + std::to_string(bound) +
         "/?a=data/live.glb&la=live&live=stream&paused=1";
}

void LiveView::publish(const SynthFrame& f, const Pose* right) {
  const EngineLocalPose local = engine_local_pose(forward_kinematics(hand_, f.pose), offsets_);
  EngineLocalPose picking_local;
  if (right)
    picking_local =
        engine_local_pose(forward_kinematics(hand_, *right), picking_offsets_, HandSide::picking);
  std::lock_guard<std::mutex> lock(mutex_);
  const std::size_t slot = published_ % kSlots;
  char* out = slots_[slot].data();
  std::size_t n = 0;
  const auto text = [&](const char* s) {
    const std::size_t w = std::min(std::strlen(s), kSlotBytes - 1 - n);
    std::memcpy(out + n, s, w);
    n += w;
  };
  const auto numbers = [&](const double* v, int count) {
    for (int i = 0; i < count; ++i) {
      const int w = std::snprintf(out + n, kSlotBytes - n, i ? ",%.9g" : "%.9g", v[i]);
      if (w > 0) n = std::min(kSlotBytes - 1, n + static_cast<std::size_t>(w));
    }
  };
  text("data: {\"time\":");
  numbers(&f.time, 1);
  text(",\"wrist\":[");
  const Vec3& t = local.translation[wrist];
  const double wrist_at[3] = {t.x, t.y, t.z};
  numbers(wrist_at, 3);
  if (right) {
    const Vec3& r = picking_local.translation[wrist];
    const double right_at[3] = {r.x, r.y, r.z};
    text("],\"right_wrist\":[");
    numbers(right_at, 3);
  }
  text("],\"rotation\":[");
  const EngineLocalPose* hands[2] = {&local, right ? &picking_local : nullptr};
  for (const EngineLocalPose* hand : hands) {
    if (!hand) break;
    for (int j = 0; j < kJointCount; ++j) {
      const Quat q = matrix_to_quat(hand->rotation[j]);
      const double xyzw[4] = {q.x, q.y, q.z, q.w};
      if (hand != &local || j) text(",");
      numbers(xyzw, 4);
    }
  }
  text("],\"goals\":[");
  double goals[kGoalStrings];
  for (int s = 0; s < kGoalStrings; ++s) goals[s] = f.goals.fret[static_cast<std::size_t>(s)];
  numbers(goals, kGoalStrings);
  text("]}\n\n");
  length_[slot] = n;
  ++published_;
}

void LiveView::take(int client) {
  if (!send_all(client, joints_event_.data(), joints_event_.size())) {
    ::close(client);
    return;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  clients_.push_back(Client{client, published_ > kSlots ? published_ - kSlots : 0});
}

void LiveView::serve() {
  std::string batch;
  while (!stop_) {
    server_->serve_once(10);
    for (std::size_t i = 0; i < clients_.size();) {
      Client& c = clients_[i];
      batch.clear();
      {
        std::lock_guard<std::mutex> lock(mutex_);
        c.next = std::max(c.next, published_ > kSlots ? published_ - kSlots : 0);
        for (; c.next < published_; ++c.next)
          batch.append(slots_[c.next % kSlots].data(), length_[c.next % kSlots]);
      }
      if (!batch.empty() && !send_all(c.fd, batch.data(), batch.size())) {
        ::close(c.fd); // the page went away
        clients_.erase(clients_.begin() + static_cast<std::ptrdiff_t>(i));
        continue;
      }
      ++i;
    }
  }
}

} // namespace frethand::cli
