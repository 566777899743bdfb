// Frames in time: frame k of a take is at time k / fps, from frame 0 at time 0. Every count of
// frames and every note's frame range comes from here, so that the training takes (GoalTrack),
// the streaming runtime (synthesizer.hpp), the performers and the CLI agree frame for frame.
// Tolerances make times on a frame boundary land alike everywhere; times far past any take
// saturate at kMaxFrames.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace frethand {

// Where frame counts saturate: 2^53 (every count exact in a double), or 2^31 where size_t has 32
// bits (WebAssembly), which still holds a year at 60 fps.
constexpr std::size_t kMaxFrames = std::size_t{1} << (sizeof(std::size_t) >= 8 ? 53 : 31);
constexpr double kMaxFramesDouble = static_cast<double>(kMaxFrames);

// The first frame at or after `time`: ceil(time * fps).
inline std::size_t first_frame_at(double time, double fps) {
  return static_cast<std::size_t>(std::clamp(std::ceil(time * fps - 1e-9), 0.0, kMaxFramesDouble));
}

// One past the last frame before `end`: a note sounding until `end` shows on frames
// [first_frame_at(onset), end_frame_at(end)), i.e. while k / fps < end.
inline std::size_t end_frame_at(double end, double fps) {
  const auto shown = [&](std::size_t k) { return static_cast<double>(k) / fps < end - 1e-12; };
  auto k = static_cast<std::size_t>(std::clamp(std::ceil(end * fps), 0.0, kMaxFramesDouble));
  while (k > 0 && !shown(k - 1)) --k; // the estimate is within a frame of the exact answer
  while (k < kMaxFrames && shown(k)) ++k;
  return k;
}

// How many frames a take of `seconds` spans: frames 0 .. first_frame_at(seconds), so the last
// frame shows the end itself (a score's last note released, the tail after it).
inline std::size_t frame_count(double seconds, double fps) {
  return first_frame_at(seconds, fps) + 1;
}

// How many frames lie within [0, seconds] (k / fps <= seconds): a motion resampled from one whose
// last frame is at `seconds` has nothing to show after it (repertoire.hpp's augmentation).
inline std::size_t frames_within(double seconds, double fps) {
  return static_cast<std::size_t>(
             std::clamp(std::floor(seconds * fps + 1e-9), 0.0, kMaxFramesDouble)) +
         1;
}

} // namespace frethand
