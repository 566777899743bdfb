// What the BVH and glTF exporters share beyond engine_skeleton.hpp: argument checks.
#pragma once

#include <frethand/core/engine_skeleton.hpp>
#include <frethand/core/hand.hpp>
#include <frethand/io/export.hpp>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace frethand::io::detail {

// Malformed exporter input is a clear error: engines would read NaN as garbage or reject it.
inline void check_animation_input(const std::vector<Pose>& poses, double fps, const char* who) {
  if (!(fps > 0) || !std::isfinite(fps))
    throw std::invalid_argument(std::string(who) + ": fps must be a positive number");
  if (poses.empty()) throw std::invalid_argument(std::string(who) + ": no poses to export");
  for (std::size_t k = 0; k < poses.size(); ++k)
    for (int i = 0; i < kPoseSize; ++i)
      if (!std::isfinite(poses[k][i]))
        throw std::invalid_argument(std::string(who) + ": pose value " + std::to_string(i) +
                                    " of frame " + std::to_string(k) + " is not finite");
}

// A picking track must match the fretting hand frame for frame.
inline void check_picking_track(const std::vector<Pose>& poses, double fps,
                                const PickingTrack* picking, const char* who) {
  if (!picking) return;
  check_animation_input(picking->poses, fps, who);
  if (picking->poses.size() != poses.size())
    throw std::invalid_argument(std::string(who) + ": the picking hand has " +
                                std::to_string(picking->poses.size()) +
                                " frames, the fretting hand " + std::to_string(poses.size()));
  if (!picking->forearm.empty() && picking->forearm.size() != poses.size())
    throw std::invalid_argument(std::string(who) + ": the forearm has " +
                                std::to_string(picking->forearm.size()) +
                                " frames, the fretting hand " + std::to_string(poses.size()));
  for (std::size_t k = 0; k < picking->forearm.size(); ++k)
    for (int i = 0; i < 3; ++i)
      if (!std::isfinite(picking->forearm[k].elbow[i]) ||
          !std::isfinite(picking->forearm[k].contact[i]))
        throw std::invalid_argument(std::string(who) + ": the forearm in frame " +
                                    std::to_string(k) + " is not finite");
}

// The picking hand's forearm of frame k in the engine frame: the bone's frame at the elbow, and
// the wrist's transform under it (translation along the bone, rotation relative to it).
struct ForearmLocal {
  Vec3 elbow{0.0};
  Mat3 rotation{1.0};
  Vec3 wrist_translation{0.0};
  Mat3 wrist_rotation{1.0};
};
inline ForearmLocal forearm_local(const Vec3& elbow, const Vec3& wrist_position,
                                  const Mat3& wrist_rotation) {
  ForearmLocal f;
  f.elbow = elbow;
  f.rotation = forearm_rotation(elbow, wrist_position);
  const Mat3 back = glm::transpose(f.rotation);
  f.wrist_translation = back * (wrist_position - elbow);
  f.wrist_rotation = back * wrist_rotation;
  return f;
}

} // namespace frethand::io::detail
