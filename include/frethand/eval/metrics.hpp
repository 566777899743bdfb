// The paper's note-accuracy metric (§6.2), pinned as docs/architecture.md §3 "Contact and the
// note-accuracy metric". Everything in frethand that reports P/R/F1 uses this file.
//
// Contact: a fretting fingertip (index..little) is in contact when the bottom of its pad
// (pad centre height - pad radius) is at most `contact_threshold` (2 mm) above the top of the
// unpressed string, and not sunk into the neck (pad bottom above -Fretboard::neck.thickness: a
// fingertip behind the board is not touching a string). It frets the string it is within half a
// string spacing of, in the fret zone it is over. Per string only the highest fretted contact
// counts. Per frame: TP = goals contacted, FP = contacts not in the goal set, FN = goals not
// contacted; P, R and F1 per frame, averaged over frames where the goal set or the contact set is
// non-empty (a zero denominator scores 0); micro-averaged P/R/F1 (sums over frames) beside them.
#pragma once

#include <frethand/core/hand.hpp>
#include <frethand/plan/goals.hpp>

#include <algorithm>
#include <array>
#include <cstddef>

namespace frethand {

// The metric's own setting; the neck's shape is the Fretboard's (NeckSection).
struct ContactOptions {
  double contact_threshold = 0.002; // pad bottom at most this far above the string top
};

// Where a fingertip pad centre sits when it presses (string, fret): one pad radius above the
// pressed string at the goal point.
inline Vec3 pad_contact_point(const Fretboard& board, const HandSkeleton& hand, int string,
                              int fret) {
  return board.goal_point(string, fret) + Vec3(0, hand.pad_radius, 0);
}

// Contacted (string, fret) set of a posed hand (world fingertip positions from FK).
inline FretSet detect_contacts(const HandFrames& frames, const Fretboard& board,
                               const HandSkeleton& hand, const ContactOptions& opt = {}) {
  FretSet contacts;
  for (int f = 1; f <= kFingerCount; ++f) {
    const Vec3 tip = frames.position[fingertip_joint(f)];
    const double pad_bottom = tip.y - hand.pad_radius;
    if (!(pad_bottom <= board.string_height + opt.contact_threshold)) continue; // NaN -> none
    if (pad_bottom < -board.neck.thickness) continue;
    const FretCell cell = board.nearest_cell(tip);
    if (cell.string > 0 && cell.fret > 0) contacts.add(cell.string, cell.fret);
  }
  return contacts;
}

// Deepest intrusion of one finger into the neck, metres (0 if none), from its MCP, PIP, DIP and
// tip positions: points along every bone and the pad (a sphere of the pad radius round the tip).
inline double chain_penetration(const std::array<Vec3, 4>& joints, const Fretboard& board,
                                const HandSkeleton& hand) {
  // Every point tested lies between two joints, so none is below the surface (where the neck
  // begins) when no joint and not the pad's bottom is: the common case of a lifted finger.
  if (std::min({joints[0].y, joints[1].y, joints[2].y, joints[3].y - hand.pad_radius}) >= 0.0)
    return 0.0;
  double deepest = 0.0;
  for (int seg = 0; seg < 3; ++seg)
    for (int k = 0; k <= 4; ++k)
      deepest = std::max(
          deepest, board.neck_depth(joints[seg] + (joints[seg + 1] - joints[seg]) * (k / 4.0)));
  return std::max(deepest, board.neck_depth(joints[3] - Vec3(0, hand.pad_radius, 0)));
}

// The deepest of index..little of a posed hand.
inline double finger_penetration(const HandFrames& frames, const Fretboard& board,
                                 const HandSkeleton& hand) {
  double deepest = 0.0;
  for (int f = 1; f <= kFingerCount; ++f) {
    const std::array<Vec3, 4> joints = {
        frames.position[finger_joint(f, 0)], frames.position[finger_joint(f, 1)],
        frames.position[finger_joint(f, 2)], frames.position[finger_joint(f, 3)]};
    deepest = std::max(deepest, chain_penetration(joints, board, hand));
  }
  return deepest;
}

// One finger given its chain in the hand frame (finger_chain) and the wrist's position and
// rotation: the IK loops keep the chains of fingers they do not move.
inline double finger_penetration(const Vec3& wrist_pos, const Mat3& wrist_rot, const FingerChain& c,
                                 const Fretboard& board, const HandSkeleton& hand) {
  std::array<Vec3, 4> joints;
  for (int k = 0; k < 4; ++k) joints[k] = wrist_pos + wrist_rot * c.position[k];
  return chain_penetration(joints, board, hand);
}

// One finger of a pose, without the whole-hand FK.
inline double finger_penetration(const Pose& pose, int finger, const Fretboard& board,
                                 const HandSkeleton& hand) {
  const FingerChain c = finger_chain(hand, finger, euler_at(pose, pose_index::mcp(finger)),
                                     pose[pose_index::pip(finger)], pose[pose_index::dip(finger)]);
  return finger_penetration(wrist_position(pose),
                            euler_to_matrix(euler_at(pose, pose_index::wrist_rotation)), c, board,
                            hand);
}

struct FrameCounts {
  int tp = 0, fp = 0, fn = 0;
};

inline FrameCounts score_frame(const FretSet& goals, const FretSet& contacts) {
  FrameCounts c;
  for (int s = 0; s < kMaxStrings; ++s) {
    const int g = goals.fret[s], k = contacts.fret[s];
    if (g > 0 && k == g)
      ++c.tp;
    else {
      c.fn += g > 0;
      c.fp += k > 0;
    }
  }
  return c;
}

// Accumulates frames; reports the frame-averaged and micro-averaged P/R/F1.
class NoteAccuracy {
public:
  void add(const FrameCounts& c) {
    tp_ += c.tp, fp_ += c.fp, fn_ += c.fn;
    if (c.tp + c.fp + c.fn == 0) return; // goal set and contact set both empty
    ++scored_frames_;
    const double p = c.tp + c.fp > 0 ? double(c.tp) / (c.tp + c.fp) : 0.0;
    const double r = c.tp + c.fn > 0 ? double(c.tp) / (c.tp + c.fn) : 0.0;
    sum_p_ += p;
    sum_r_ += r;
    sum_f1_ += p + r > 0 ? 2 * p * r / (p + r) : 0.0;
  }
  void add(const FretSet& goals, const FretSet& contacts) { add(score_frame(goals, contacts)); }

  std::size_t scored_frames() const { return scored_frames_; }
  double precision() const { return mean(sum_p_); }
  double recall() const { return mean(sum_r_); }
  double f1() const { return mean(sum_f1_); }
  double micro_precision() const { return tp_ + fp_ > 0 ? double(tp_) / double(tp_ + fp_) : 0.0; }
  double micro_recall() const { return tp_ + fn_ > 0 ? double(tp_) / double(tp_ + fn_) : 0.0; }
  double micro_f1() const {
    const double p = micro_precision(), r = micro_recall();
    return p + r > 0 ? 2 * p * r / (p + r) : 0.0;
  }

private:
  double mean(double sum) const { return scored_frames_ ? sum / double(scored_frames_) : 0.0; }
  std::size_t tp_ = 0, fp_ = 0, fn_ = 0, scored_frames_ = 0;
  double sum_p_ = 0, sum_r_ = 0, sum_f1_ = 0;
};

// Everything `frethand eval` reports for a sequence of poses sampled at fps from time 0.
struct EvaluationResult {
  NoteAccuracy accuracy;
  std::size_t frames = 0;
  int joint_limit_violations = 0; // DOFs outside the limits, summed over frames
  double max_penetration = 0;     // metres
  double wrist_jerk = 0;          // mean |d3 wrist position / dt3| over the frames, m/s^3
};

template <class PoseRange>
EvaluationResult evaluate_poses(const PoseRange& poses, double fps, const Score& score,
                                const Fretboard& board, const HandSkeleton& hand,
                                const JointLimits& limits, const ContactOptions& opt = {}) {
  EvaluationResult r;
  const GoalTrack goals(score, fps);
  std::size_t k = 0;
  // Wrist jerk by third differences of the last four wrist positions (jitter shows up here).
  std::array<Vec3, 4> recent{};
  double jerk_sum = 0;
  std::size_t jerk_count = 0;
  for (const Pose& p : poses) {
    for (int i = 0; i < 3; ++i) recent[i] = recent[i + 1];
    recent[3] = wrist_position(p);
    if (k >= 3) {
      jerk_sum +=
          glm::length(recent[3] - 3.0 * recent[2] + 3.0 * recent[1] - recent[0]) * fps * fps * fps;
      ++jerk_count;
    }
    const HandFrames frames = forward_kinematics(hand, p);
    r.accuracy.add(goals.at(k), detect_contacts(frames, board, hand, opt));
    r.joint_limit_violations += count_limit_violations(p, limits);
    r.max_penetration = std::max(r.max_penetration, finger_penetration(frames, board, hand));
    ++k;
  }
  r.frames = k;
  r.wrist_jerk = jerk_count ? jerk_sum / double(jerk_count) : 0.0;
  return r;
}

} // namespace frethand
