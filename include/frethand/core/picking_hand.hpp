// The picking (right) hand: the fretting hand's joint layout, pose vector, skeleton, limits and
// FK (hand.hpp), mirrored, and the plectrum it holds.
//
// Mirror: hand.hpp computes, in right-handed arithmetic, a hand whose thumb lies on its frame's
// +z side; in the fretboard frame, a physical mirror image of a right-handed frame, that is a
// left hand. The same arithmetic in a physically right-handed frame is a right hand. So the
// right hand's pose lives in the **picking frame**, the fretboard frame reflected by
// M = diag(1, 1, -1) (the exporters' engine frame, engine_skeleton.hpp: x across from string 1,
// y up, z from the bridge towards the nut), and its joints in the fretboard frame are M applied
// to hand.hpp's FK. Every joint keeps the left hand's limits; only the wrist's box moves over the
// body. The IK of ik.hpp works unchanged on targets given in the picking frame.
#pragma once

#include <frethand/core/engine_skeleton.hpp>
#include <frethand/core/guitar_body.hpp>
#include <frethand/core/hand.hpp>

#include <algorithm>
#include <array>
#include <cmath>

namespace frethand {

// Fretboard frame <-> picking frame (the reflection is its own inverse).
inline Vec3 to_picking_frame(const Vec3& p) { return mirror_to_engine(p); }
inline Vec3 from_picking_frame(const Vec3& p) { return mirror_to_engine(p); }

// The right hand's joints in the fretboard frame for a pose in the picking frame.
inline HandFrames picking_hand_frames(const HandSkeleton& hand, const Pose& pose) {
  HandFrames f = forward_kinematics(hand, pose);
  for (int j = 0; j < kJointCount; ++j) {
    f.position[j] = from_picking_frame(f.position[j]);
    f.rotation[j] = mirror_to_engine(f.rotation[j]);
    f.local_rotation[j] = mirror_to_engine(f.local_rotation[j]);
  }
  return f;
}

// Table 2's joint limits, the wrist's position box over the body's picking zone and above the
// strings, in the picking frame (z negated: from 0.4 to 1.3 scale lengths past the nut).
inline JointLimits picking_hand_limits(const Fretboard& board) {
  JointLimits l = table2_limits();
  const double lo[3] = {-0.15, -0.03, -1.3 * board.scale_length};
  const double hi[3] = {0.20, 0.22, -0.4 * board.scale_length};
  for (int i = 0; i < 3; ++i) {
    l.lower[pose_index::wrist_position + i] = lo[i];
    l.upper[pose_index::wrist_position + i] = hi[i];
  }
  return l;
}

// The right forearm, a bone from the elbow to the wrist: an adult's is about 0.26 m long (0.146
// of a 1.75 m stature, Drillis and Contini).
constexpr double kForearmLength = 0.26;
// Its radius as drawn (the viewer's limb, from the glTF's extras): the bone runs this far above
// the top where it crosses the body's edge, so the drawn arm lies on the edge.
constexpr double kForearmRadius = 0.012;
// The forearm's direction from the wrist in the top's plane, 45 degrees from x (across, towards
// the bass side) to z (away from the neck): the elbow hangs by the player's side behind the lower
// bout, so the forearm comes to the wrist at about 45 degrees to the strings; steeper, a wrist
// held high (0.13 m over the strings) would lie farther than the forearm's length from the edge.
constexpr double kForearmAcross = 0.70710678118654752, kForearmAlong = 0.70710678118654752;

// The body's forearm rest (GuitarBody::forearm_rest_point) as a polyline of evenly spaced
// points: its chords keep within 0.01 mm of the outline, and a frame's placement reads points
// instead of solving the outline again.
struct ForearmRest {
  static constexpr int kPoints = 129;
  std::array<Vec3, kPoints> point{};
  ForearmRest(const Fretboard& board, const GuitarBody& body) {
    for (int i = 0; i < kPoints; ++i)
      point[static_cast<std::size_t>(i)] = body.forearm_rest_point(board, i / (kPoints - 1.0));
  }
};

// Where the forearm of one frame lies (fretboard frame): from the elbow, over `contact` on the
// body's edge, to the wrist.
struct ForearmPlacement {
  Vec3 contact{0.0}; // on the forearm rest, kForearmRadius above the top
  Vec3 elbow{0.0};   // kForearmLength from the wrist through `contact`
};

// The forearm of a wrist at `wrist` (fretboard frame): the contact is where the wrist's ray in
// the top's plane (kForearmAcross, kForearmAlong) meets the rest, lifted by kForearmRadius, and
// the elbow lies kForearmLength from the wrist through it. Seen from a wrist over the strings the
// rest's points turn one way about it, from the bridge end to the far end, so which side of the
// ray a point lies changes once: bisection finds that chord, and the ray meets it at one point
// (seven steps, no allocation), moving continuously with the wrist. A ray that misses the rest
// takes the end nearer the ray: the fingers' wrist, nearer the neck than the pick's, sends its
// ray past the waist and crosses the edge at the rest's bridge end.
inline ForearmPlacement place_forearm(const ForearmRest& rest, const Vec3& wrist) {
  constexpr int last = ForearmRest::kPoints - 1;
  const auto at = [&](int i) { return rest.point[static_cast<std::size_t>(i)]; };
  // Signed distance of point i from the ray's line in plan view.
  const auto side = [&](int i) {
    const Vec3 d = at(i) - wrist;
    return kForearmAcross * d.z - kForearmAlong * d.x;
  };
  const double side_first = side(0), side_last = side(last);
  Vec3 on_rest;
  if ((side_first < 0) == (side_last < 0)) {
    on_rest = at(std::abs(side_first) <= std::abs(side_last) ? 0 : last);
  } else {
    int lo = 0, hi = last; // side(lo) has side_first's sign, side(hi) the other
    while (hi - lo > 1) {
      const int mid = (lo + hi) / 2;
      ((side(mid) < 0) == (side_first < 0) ? lo : hi) = mid;
    }
    const double s_lo = side(lo), s_hi = side(hi);
    on_rest = at(lo) + (at(hi) - at(lo)) * (s_lo / (s_lo - s_hi));
  }
  ForearmPlacement f;
  f.contact = on_rest + Vec3(0, kForearmRadius, 0);
  f.elbow = wrist + glm::normalize(f.contact - wrist) * kForearmLength;
  return f;
}

// A standard plectrum (a 351-shape medium pick) as a rigid body held between the thumb's pad and
// the side of the index's distal phalanx: its centre between the two pads, its tip `tip_reach`
// beyond the centre; thickness for the intrusion test.
struct Plectrum {
  double tip_reach = 0.012;   // grip centre to tip
  double thickness = 0.00071; // a medium pick
};

// Where the plectrum is in the fretboard frame for one frame.
struct PlectrumPlacement {
  Vec3 grip{0.0}; // centre, between the thumb and the index
  Vec3 tip{0.0};  // the point that plucks
};

// A fretboard-frame point in the wrist frame of a picking-hand pose (the plectrum's grip and tip
// are constant there: it is rigid in the grip).
inline Vec3 in_picking_wrist_frame(const Pose& pose, const Vec3& p) {
  const Mat3 r = euler_to_matrix(euler_at(pose, pose_index::wrist_rotation));
  return glm::transpose(r) * (to_picking_frame(p) - wrist_position(pose));
}

// The thumb's pad centre of `pose`, whose wrist is at `wrist_pos` rotated by `wrist_rot`:
// forward_kinematics' thumb chain alone, in its arithmetic (the same point), for the thumb's
// IK and grid, which evaluate it many times.
inline Vec3 thumb_tip_position(const HandSkeleton& s, const Pose& p, const Vec3& wrist_pos,
                               const Mat3& wrist_rot) {
  Mat3 chain = s.thumb_rest * euler_to_matrix(euler_at(p, pose_index::thumb_base));
  Vec3 pos = s.thumb_cmc_offset + chain * Vec3(s.bone[0][0], 0, 0);
  chain = chain * axis_rotation(1, p[pose_index::thumb_pip]);
  pos += chain * Vec3(s.bone[0][1], 0, 0);
  chain = chain * axis_rotation(1, p[pose_index::thumb_dip]);
  pos += chain * Vec3(s.bone[0][2], 0, 0);
  return wrist_pos + wrist_rot * pos;
}

// IK for the thumb: its CMC's three angles and its "PIP" flexion (the "DIP" following at
// `dip_per_pip`), by damped least squares from the pose's current thumb (bounded iterations, a
// step of at most 0.3 rad per angle, so a start near the answer stays in its basin). The thumb
// has no hard limits (Table 2); PIP stays within 0..80 degrees. target: the thumb pad centre in
// the frame of `pose` (for the picking hand, the picking frame). Returns the remaining distance,
// metres; writes the thumb into `pose`.
inline double solve_thumb_ik(const HandSkeleton& hand, Pose& pose, const Vec3& target,
                             double dip_per_pip = 0.8, int iterations = 12) {
  constexpr int kVars = 4; // CMC x, y, z, PIP
  const auto set = [&](Pose& p, const double q[kVars]) {
    for (int i = 0; i < 3; ++i) p[pose_index::thumb_base + i] = q[i];
    p[pose_index::thumb_pip] = q[3];
    p[pose_index::thumb_dip] = dip_per_pip * q[3];
  };
  const Mat3 wrist_rot = euler_to_matrix(euler_at(pose, pose_index::wrist_rotation));
  const Vec3 wrist_pos = wrist_position(pose);
  const auto tip = [&](const double q[kVars]) {
    Pose p = pose;
    set(p, q);
    return thumb_tip_position(hand, p, wrist_pos, wrist_rot);
  };
  double q[kVars] = {pose[pose_index::thumb_base], pose[pose_index::thumb_base + 1],
                     pose[pose_index::thumb_base + 2], pose[pose_index::thumb_pip]};
  Vec3 r = tip(q) - target;
  double lambda = 1e-4;
  constexpr double h = 1e-6;
  for (int it = 0; it < iterations && glm::dot(r, r) > 1e-10; ++it) {
    Vec3 jac[kVars]; // d tip / d q_i
    for (int i = 0; i < kVars; ++i) {
      double qh[kVars] = {q[0], q[1], q[2], q[3]};
      qh[i] += h;
      jac[i] = (tip(qh) - target - r) / h;
    }
    Mat3 jjt(0.0);
    for (int i = 0; i < kVars; ++i) jjt += glm::outerProduct(jac[i], jac[i]);
    bool improved = false;
    for (int tries = 0; tries < 6 && !improved; ++tries) {
      Mat3 damped = jjt;
      for (int i = 0; i < 3; ++i) damped[i][i] += lambda;
      const Vec3 y = glm::inverse(damped) * r;
      double qn[kVars];
      for (int i = 0; i < kVars; ++i) qn[i] = q[i] - std::clamp(glm::dot(jac[i], y), -0.3, 0.3);
      qn[3] = std::clamp(qn[3], 0.0, deg(80));
      const Vec3 rn = tip(qn) - target;
      if (glm::dot(rn, rn) < glm::dot(r, r)) {
        std::copy(qn, qn + kVars, q);
        r = rn;
        lambda = std::max(lambda * 0.3, 1e-9);
        improved = true;
      } else {
        lambda *= 10;
      }
    }
    if (!improved) break;
  }
  set(pose, q);
  return glm::length(r);
}

// The thumb's CMC angles on a coarse grid (13 steps per angle) that bring its pad nearest the
// target, PIP and DIP as `pose` has them: written into `pose`; returns the distance left. Both
// hands' thumbs start here (the fretting teacher's behind the neck, the picking hand's).
inline double place_thumb_on_grid(const HandSkeleton& hand, Pose& pose, const Vec3& target) {
  double best = 1e300;
  Vec3 best_euler(0.0);
  const Mat3 wrist_rot = euler_to_matrix(euler_at(pose, pose_index::wrist_rotation));
  const Vec3 wrist_pos = wrist_position(pose);
  constexpr int steps = 13;
  for (int a = 0; a < steps; ++a)
    for (int b = 0; b < steps; ++b)
      for (int c = 0; c < steps; ++c) {
        const Vec3 e(-kPi + 2 * kPi * a / (steps - 1), -kPi / 2 + kPi * b / (steps - 1),
                     -kPi + 2 * kPi * c / (steps - 1));
        Pose p = pose;
        for (int i = 0; i < 3; ++i) p[pose_index::thumb_base + i] = e[i];
        const double d = glm::length(thumb_tip_position(hand, p, wrist_pos, wrist_rot) - target);
        if (d < best) best = d, best_euler = e;
      }
  for (int i = 0; i < 3; ++i) pose[pose_index::thumb_base + i] = best_euler[i];
  return best;
}

// solve_thumb_ik from the grid's nearest start.
inline double seed_thumb_ik(const HandSkeleton& hand, Pose& pose, const Vec3& target,
                            double dip_per_pip = 0.8) {
  place_thumb_on_grid(hand, pose, target);
  return solve_thumb_ik(hand, pose, target, dip_per_pip, 60);
}

} // namespace frethand
