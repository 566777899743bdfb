// What the BVH and glTF exporters share beyond engine_skeleton.hpp: argument checks.
#pragma once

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
}

} // namespace frethand::io::detail
