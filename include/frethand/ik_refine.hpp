// IK refinement of predicted poses (paper §5.5, and beyond it).
//
// The paper's post-process: for each goal the nearest predicted fingertip is assigned (the
// next-nearest if that one is taken), blended linearly to the goal over 5 frames, and kept until
// its predicted position drifts past a threshold from the goal or the goal clears; a released
// fingertip blends back to its prediction over 5 frames; two-bone IK (ik.hpp) moves the finger.
// What frethand adds, so that the accuracy bar holds without visible artefacts:
//  * look-ahead: goals starting within the blend window are assigned early, so the blend ends
//    at the onset rather than 5 frames after it (the synthesizer knows the future goals);
//  * a free fingertip resting on a string it should not press is lifted clear of it;
//  * a wrist correction: when an assigned goal is out of the finger's reach the wrist follows
//    part of the residual, low-pass filtered, and relaxes back when no longer needed;
//  * no finger may sink more than 0.1 mm into the neck (place_fingertip).
// All state is fixed-size: refine() neither allocates nor throws.
#pragma once

#include <frethand/goals.hpp>
#include <frethand/ik.hpp>
#include <frethand/metrics.hpp>

#include <array>
#include <limits>

namespace frethand {

// Solve a finger's IK to `target` and, if the result enters the neck (an unreachable target's
// closest point can), raise the target and solve again; bounded retries.
inline FingerIkResult place_fingertip(const HandSkeleton& hand, const Fretboard& board,
                                      const JointLimits& limits, Pose& pose, int finger,
                                      Vec3 target) {
  FingerIkResult r = solve_finger_ik(hand, limits, pose, finger, target);
  for (int retry = 0; retry < 4; ++retry) {
    const double pen = finger_penetration(pose, finger, board, hand);
    if (pen < 1e-4) break;
    target.y += pen + 0.002;
    r = solve_finger_ik(hand, limits, pose, finger, target);
  }
  return r;
}

// The direction a hand backs away from the neck when a finger meets its edge: up and to the
// treble side, where the hand comes from.
inline Vec3 away_from_neck() { return glm::normalize(Vec3(-0.6, 0.8, 0.0)); }

struct IkRefineOptions {
  int blend_frames = 5;               // paper §5.5
  double drift_threshold = 0.04;      // m: prediction this far from its goal releases it
  double lift_clearance = 0.004;      // m above the contact threshold for a lifted free finger
  double wrist_follow = 0.5;          // share of the residual the wrist takes per frame
  double wrist_relax = 0.9;           // per-frame decay of the wrist correction when not needed
  double max_wrist_correction = 0.03; // m
};

class IkRefiner {
public:
  explicit IkRefiner(IkRefineOptions options = {}) : opt_(options) {}

  void reset() {
    assigned_.fill(0);
    weight_.fill(0.0);
    wrist_offset_ = Vec3(0.0);
    clearance_ = Vec3(0.0);
  }

  // lookahead[k] is the goal set k frames from now (k = 0: this frame), k < frames.
  // Refines `pose` (the clamped prediction) in place.
  void refine(Pose& pose, const FretSet* lookahead, int frames, const Fretboard& board,
              const HandSkeleton& hand, const JointLimits& limits) {
    const HandFrames predicted = forward_kinematics(hand, pose);
    std::array<Vec3, kFingerCount + 1> tip{};
    for (int f = 1; f <= kFingerCount; ++f) tip[f] = predicted.position[fingertip_joint(f)];

    // 1. Goals now or starting within the blend window: keep or make assignments.
    std::array<int, kMaxStrings> goal_fret{};
    for (int s = 0; s < kMaxStrings; ++s) {
      for (int k = 0; k < std::min(frames, opt_.blend_frames + 1); ++k) {
        if (lookahead[k].fret[s] > 0) {
          goal_fret[s] = lookahead[k].fret[s];
          break;
        }
      }
    }
    std::array<int, kFingerCount + 1> finger_goal{}; // string per finger, 0 = free
    for (int s = 0; s < kMaxStrings; ++s) {
      int& f = assigned_[s];
      if (goal_fret[s] == 0) {
        f = 0;
        continue;
      }
      const Vec3 goal = pad_contact_point(board, hand, s + 1, goal_fret[s]);
      if (f != 0 && (assigned_fret_[s] != goal_fret[s] || finger_goal[f] != 0 ||
                     glm::length(tip[f] - goal) > opt_.drift_threshold))
        f = 0;
      if (f == 0) {
        double best = std::numeric_limits<double>::infinity();
        for (int c = 1; c <= kFingerCount; ++c) {
          const double d = glm::length(tip[c] - goal);
          if (finger_goal[c] == 0 && d < best) best = d, f = c;
        }
      }
      assigned_fret_[s] = goal_fret[s];
      if (f != 0) {
        finger_goal[f] = s + 1;
        target_[f] = goal;
      }
    }

    // 2. Blend weights: towards 1 while assigned, back to 0 when released.
    const double step = 1.0 / std::max(1, opt_.blend_frames);
    for (int f = 1; f <= kFingerCount; ++f)
      weight_[f] =
          finger_goal[f] ? std::min(1.0, weight_[f] + step) : std::max(0.0, weight_[f] - step);

    // 3. Fingertips to their blended targets. A free finger on a string it should not press is
    //    lifted clear of it; one inside the neck is lifted out (place_fingertip); if segments
    //    still meet the neck's edge, the wrist backs away a little (fading when not needed).
    clearance_ *= opt_.wrist_relax;
    Pose out = pose;
    Vec3 residual(0.0);
    int residual_count = 0;
    for (int attempt = 0; attempt < 4; ++attempt) {
      out = pose;
      for (int i = 0; i < 3; ++i)
        out[pose_index::wrist_position + i] += wrist_offset_[i] + clearance_[i];
      residual = Vec3(0.0);
      residual_count = 0;
      double deepest = 0;
      for (int f = 1; f <= kFingerCount; ++f) {
        Vec3 target = tip[f] + (target_[f] - tip[f]) * weight_[f];
        if (weight_[f] == 0.0) {
          const double clear = board.string_height + ContactOptions{}.contact_threshold +
                               opt_.lift_clearance + hand.pad_radius;
          const FretCell cell = board.nearest_cell(tip[f]);
          const bool on_wrong_string = cell.string != 0 && cell.fret != 0 && tip[f].y < clear;
          if (on_wrong_string)
            target.y = clear;
          else if (finger_penetration(out, f, board, hand) < 1e-4)
            continue;
        }
        const FingerIkResult r = place_fingertip(hand, board, limits, out, f, target);
        if (finger_goal[f] && weight_[f] >= 1.0 && !r.reached) {
          residual += target - r.tip;
          ++residual_count;
        }
        deepest = std::max(deepest, finger_penetration(out, f, board, hand));
      }
      if (deepest < 3e-4) break;
      clearance_ += away_from_neck() * 0.002;
    }

    // 4. Wrist correction for goals out of reach, relaxing when none are.
    if (residual_count > 0) {
      wrist_offset_ += residual * (opt_.wrist_follow / residual_count);
      const double len = glm::length(wrist_offset_);
      if (len > opt_.max_wrist_correction) wrist_offset_ *= opt_.max_wrist_correction / len;
    } else {
      wrist_offset_ *= opt_.wrist_relax;
    }
    pose = out;
  }

  const Vec3& wrist_offset() const { return wrist_offset_; }

private:
  IkRefineOptions opt_;
  std::array<int, kMaxStrings> assigned_{};      // finger per string, 0 = none
  std::array<int, kMaxStrings> assigned_fret_{}; // the fret that assignment was for
  std::array<double, kFingerCount + 1> weight_{};
  std::array<Vec3, kFingerCount + 1> target_{};
  Vec3 wrist_offset_{0.0};
  Vec3 clearance_{0.0};
};

} // namespace frethand
