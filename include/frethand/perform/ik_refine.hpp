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

#include <frethand/eval/metrics.hpp>
#include <frethand/perform/ik.hpp>
#include <frethand/perform/neck_clearance.hpp>
#include <frethand/plan/goals.hpp>

#include <array>
#include <limits>

namespace frethand {

namespace detail {
// How deep the finger an IK result posed lies in the neck, m.
inline double solved_penetration(const HandSkeleton& hand, const Fretboard& board,
                                 const WristFrame& wrist, int finger, const FingerIkResult& r) {
  return finger_penetration(wrist.position, wrist.rotation,
                            finger_chain(hand, finger, r.mcp_euler, r.pip, r.dip), board, hand);
}
} // namespace detail

// Solve a finger's IK to `target` and, if the result enters the neck (an unreachable target's
// closest point can), raise the target and solve again; bounded retries. Returns how deep the
// finger still is in the neck, m. `wrist` is wrist_frame(pose). A `warm` start (IkWarmStart)
// seeds the local search and each retry starts from the solve before it.
inline double place_fingertip(const HandSkeleton& hand, const Fretboard& board,
                              const JointLimits& limits, const WristFrame& wrist, Pose& pose,
                              int finger, Vec3 target, IkSearch search = IkSearch::closest,
                              IkWarmStart* warm = nullptr) {
  const auto solve = [&] {
    return detail::solved_penetration(
        hand, board, wrist, finger,
        solve_finger_ik(hand, limits, wrist, pose, finger, target, 1e-4, search, warm));
  };
  double pen = solve();
  for (int retry = 0; retry < 4 && pen >= 1e-4; ++retry) {
    target.y += pen + 0.002;
    pen = solve();
  }
  return pen;
}
inline double place_fingertip(const HandSkeleton& hand, const Fretboard& board,
                              const JointLimits& limits, Pose& pose, int finger, Vec3 target,
                              IkSearch search = IkSearch::closest) {
  return place_fingertip(hand, board, limits, wrist_frame(pose), pose, finger, target, search);
}

struct IkRefineOptions {
  int blend_frames = 5; // paper §5.5
  // m: a prediction this far from its goal releases it (paper §5.5). Off by default: with the
  // wrist correction a held goal stays reachable, and releasing made weak predictions thrash.
  double drift_threshold = 1.0;
  double lift_clearance = 0.004;      // m above the contact threshold for a lifted free finger
  double wrist_follow = 0.5;          // share of the residual the wrist takes per frame
  double wrist_relax = 0.9;           // per-frame decay of the wrist correction when not needed
  double max_wrist_correction = 0.05; // m
  // The metric's contact rule (metrics.hpp): a lifted free finger clears its threshold.
  ContactOptions contact;
  // Segments still in the neck after the fingertips are placed: the wrist backs away by the
  // intrusion and a millimetre per attempt (NeckClearanceOptions' defaults).
  NeckClearanceOptions clear_neck;
};

class IkRefiner {
public:
  explicit IkRefiner(IkRefineOptions options = {})
      : opt_(options), clearance_(options.clear_neck) {}

  void reset() {
    assigned_.fill(Assignment{});
    warm_.fill(IkWarmStart{});
    weight_.fill(0.0);
    wrist_offset_ = Vec3(0.0);
    clearance_.reset();
  }

  // lookahead[k] is the goal set k frames from now (k = 0: this frame), k < frames.
  // Refines `pose` (the clamped prediction) in place.
  void refine(Pose& pose, const FretSet* lookahead, int frames, const Fretboard& board,
              const HandSkeleton& hand, const JointLimits& limits) {
    // The fingers' chains in the hand frame are computed once: the refinement moves the wrist
    // only in position, so a finger it leaves alone is placed by them wherever the wrist goes.
    const WristFrame predicted = wrist_frame(pose);
    std::array<FingerChain, kFingerCount + 1> chain;
    std::array<Vec3, kFingerCount + 1> tip{};
    for (int f = 1; f <= kFingerCount; ++f) {
      chain[f] = finger_chain(hand, f, euler_at(pose, pose_index::mcp(f)), pose[pose_index::pip(f)],
                              pose[pose_index::dip(f)]);
      tip[f] = predicted.position + predicted.rotation * chain[f].position[3];
    }

    // 1. Goals: per string the one sounding now, and the next different one starting within
    //    blend_frames - 1 frames (so its blend reaches it on its onset frame; a new note on a
    //    busy string is taken by another finger while the first still holds). Assignments are
    //    kept by (string, fret) while the goal lasts and its finger's prediction stays near.
    struct Goal {
      int string, fret;
    };
    std::array<Goal, 2 * kMaxStrings> goals{};
    int goal_count = 0;
    for (int pass = 0; pass < 2; ++pass) {
      for (int s = 0; s < kMaxStrings; ++s) {
        const int now = frames > 0 ? lookahead[0].fret[s] : 0;
        if (pass == 0) {
          if (now > 0) goals[goal_count++] = Goal{s + 1, now};
          continue;
        }
        for (int k = 1; k < std::min(frames, opt_.blend_frames); ++k) {
          const int next = lookahead[k].fret[s];
          if (next > 0 && next != now) {
            goals[goal_count++] = Goal{s + 1, next};
            break;
          }
        }
      }
    }
    std::array<int, kFingerCount + 1> finger_goal{}; // 1 + goal index per finger, 0 = free
    std::array<Assignment, kFingerCount + 1> kept{};
    for (int g = 0; g < goal_count; ++g) {
      const Vec3 goal = pad_contact_point(board, hand, goals[g].string, goals[g].fret);
      int f = 0;
      for (int c = 1; c <= kFingerCount; ++c)
        if (assigned_[c].string == goals[g].string && assigned_[c].fret == goals[g].fret &&
            finger_goal[c] == 0 && glm::length(tip[c] - goal) <= opt_.drift_threshold)
          f = c;
      if (f == 0) {
        double best = std::numeric_limits<double>::infinity();
        for (int c = 1; c <= kFingerCount; ++c) {
          const double d = glm::length(tip[c] - goal);
          if (finger_goal[c] == 0 && d < best) best = d, f = c;
        }
      }
      if (f == 0) continue; // more goals than fingers
      finger_goal[f] = g + 1;
      target_[f] = goal;
      kept[f] = Assignment{goals[g].string, goals[g].fret};
    }
    // A finger's last solution seeds its next solve while it keeps its goal.
    for (int f = 1; f <= kFingerCount; ++f)
      if (kept[f].string != assigned_[f].string || kept[f].fret != assigned_[f].fret ||
          kept[f].string == 0)
        warm_[f].valid = false;
    assigned_ = kept;

    // 2. Blend weights: towards 1 while assigned, back to 0 when released.
    const double step = 1.0 / std::max(1, opt_.blend_frames);
    for (int f = 1; f <= kFingerCount; ++f)
      weight_[f] =
          finger_goal[f] ? std::min(1.0, weight_[f] + step) : std::max(0.0, weight_[f] - step);

    // 3. Wrist correction: the wrist takes a share of what the assigned fingers lack to reach
    //    their goals (from the look-ahead on, so it has arrived by the onset); it relaxes when
    //    nothing is out of reach.
    {
      Pose probe = pose;
      const WristFrame test{predicted.position + wrist_offset_, predicted.rotation};
      Vec3 need(0.0);
      int lacking = 0;
      for (int f = 1; f <= kFingerCount; ++f) {
        if (!finger_goal[f]) continue;
        const FingerIkResult r =
            solve_finger_ik(hand, limits, test, probe, f, target_[f], 1e-4, IkSearch::closed_form);
        if (r.error > 1e-3) need += target_[f] - r.tip, ++lacking;
        // Reached, but through the neck's edge: the wrist must back away from the neck.
        else if (const double pen = detail::solved_penetration(hand, board, test, f, r); pen > 3e-4)
          need += away_from_neck() * (pen + 0.002), ++lacking;
      }
      if (lacking > 0) {
        wrist_offset_ += need * (opt_.wrist_follow / lacking);
        const double len = glm::length(wrist_offset_);
        if (len > opt_.max_wrist_correction) wrist_offset_ *= opt_.max_wrist_correction / len;
      } else {
        wrist_offset_ *= opt_.wrist_relax;
      }
    }

    // 4. Fingertips to their blended targets. A free finger on a string it should not press is
    //    lifted clear of it; one inside the neck is lifted out (place_fingertip); if segments
    //    still meet the neck's edge, the wrist backs away a little (NeckClearance).
    const double clear = board.string_height + opt_.contact.contact_threshold +
                         opt_.lift_clearance + hand.pad_radius;
    Pose out = pose;
    clearance_.clear([&](const Vec3& clearance) {
      out = pose;
      for (int i = 0; i < 3; ++i)
        out[pose_index::wrist_position + i] += wrist_offset_[i] + clearance[i];
      const WristFrame wrist{wrist_position(out), predicted.rotation};
      double deepest = 0;
      for (int f = 1; f <= kFingerCount; ++f) {
        Vec3 target = tip[f] + (target_[f] - tip[f]) * weight_[f];
        // Blending in or out, the pad travels above the strings: it touches only its own goal,
        // and only once the blend is complete.
        if (weight_[f] > 0.0 && weight_[f] < 1.0) target.y = std::max(target.y, clear);
        if (weight_[f] == 0.0) {
          // Where the wrist corrections put this free fingertip.
          const Vec3 now = wrist.position + wrist.rotation * chain[f].position[3];
          const FretCell cell = board.nearest_cell(now);
          const bool on_wrong_string = cell.string != 0 && cell.fret != 0 && now.y < clear;
          if (on_wrong_string)
            target = Vec3(now.x, clear, now.z);
          else if (finger_penetration(wrist.position, wrist.rotation, chain[f], board, hand) < 1e-4)
            continue;
        }
        deepest = std::max(deepest,
                           place_fingertip(hand, board, limits, wrist, out, f, target,
                                           IkSearch::local, finger_goal[f] ? &warm_[f] : nullptr));
      }
      return deepest;
    });

    pose = out;
  }

  const Vec3& wrist_offset() const { return wrist_offset_; }
  // Whether the latest refine() moved `finger` (1..4) onto a goal or blended it towards or away
  // from one.
  bool holds_goal(int finger) const { return weight_[finger] > 0.0; }

private:
  IkRefineOptions opt_;
  struct Assignment {
    int string = 0, fret = 0; // the goal a finger is assigned to; 0 = none
  };
  std::array<Assignment, kFingerCount + 1> assigned_{};
  std::array<IkWarmStart, kFingerCount + 1> warm_{};
  std::array<double, kFingerCount + 1> weight_{};
  std::array<Vec3, kFingerCount + 1> target_{};
  Vec3 wrist_offset_{0.0};
  NeckClearance clearance_;
};

} // namespace frethand
