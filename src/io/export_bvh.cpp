// BVH exporter: the fretting hand, and the picking hand with its plectrum (and its forearm, the
// wrist's parent) when given, under a root "neck" joint (docs/skeleton.md).
#include "animation_export.hpp"

#include <frethand/core/engine_skeleton.hpp>
#include <frethand/core/picking_hand.hpp>
#include <frethand/io/export.hpp>

#include <array>
#include <cmath>
#include <cstdio>
#include <string>

namespace frethand::io {

namespace {

constexpr double kRadToDeg = 180.0 / kPi;

// The Euler XYZ triple of a rotation closest to the previous frame's: (a, b, c) and
// (a + pi, pi - b, c + pi) are the same rotation, and each angle may move by 2 pi. BVH players
// interpolate the numbers, so a jump from +179 to -179 degrees would spin the joint.
Vec3 continuous_euler(const Mat3& r, const Vec3& previous) {
  const Vec3 e = matrix_to_euler(r);
  const Vec3 candidates[2] = {e, Vec3(e.x + kPi, kPi - e.y, e.z + kPi)};
  Vec3 best{};
  double best_distance = -1;
  for (Vec3 c : candidates) {
    for (int i = 0; i < 3; ++i) c[i] += 2 * kPi * std::round((previous[i] - c[i]) / (2 * kPi));
    const Vec3 d = c - previous;
    const double distance = glm::dot(d, d);
    if (best_distance < 0 || distance < best_distance) best = c, best_distance = distance;
  }
  return best;
}

class BvhWriter {
public:
  BvhWriter(std::ostream& out, const HandSkeleton& hand, const AnimationExportOptions& options,
            const PickingTrack* picking)
      : out_(out), options_(options),
        picking_(picking), offsets_{engine_bone_offsets(hand, HandSide::fretting),
                                    engine_bone_offsets(hand, HandSide::picking)},
        pad_end_(hand.pad_radius * options.bvh_units_per_metre),
        forearm_(picking && !picking->forearm.empty()) {
    // Under the forearm the wrist sits at the bone's end (its channels carry the exact place).
    if (forearm_) offsets_[1][wrist] = Vec3(kForearmLength, 0, 0);
  }

  void hierarchy() {
    out_ << "HIERARCHY\nROOT " << kNeckJointName << "\n{\n";
    line(1, "OFFSET 0.000000 0.000000 0.000000");
    line(1, "CHANNELS 6 Xposition Yposition Zposition Xrotation Yrotation Zrotation");
    joint(HandSide::fretting, wrist, 1);
    if (forearm_) {
      line(1, std::string("JOINT ") + forearm_name(options_.naming));
      line(1, "{");
      offset(2, Vec3(0.0));
      line(2, "CHANNELS 6 Xposition Yposition Zposition Xrotation Yrotation Zrotation");
      joint(HandSide::picking, wrist, 2);
      line(1, "}");
    } else if (picking_) {
      joint(HandSide::picking, wrist, 1);
    }
    out_ << "}\n";
  }

  void motion(const std::vector<Pose>& poses, double fps, const HandSkeleton& hand) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.9g", 1.0 / fps);
    out_ << "MOTION\nFrames: " << poses.size() << "\nFrame Time: " << buf << '\n';
    std::array<std::array<Vec3, kJointCount>, 2> previous{};
    Vec3 previous_forearm(0.0);
    for (std::size_t k = 0; k < poses.size(); ++k) {
      out_ << "0 0 0 0 0 0"; // the neck
      hand_channels(HandSide::fretting, hand, poses[k], previous[0], nullptr, previous_forearm);
      if (picking_) {
        hand_channels(HandSide::picking, hand, picking_->poses[k], previous[1],
                      forearm_ ? &picking_->forearm[k].elbow : nullptr, previous_forearm);
        if (picking_->plectrum) out_ << " 0.000000 0.000000 0.000000";
      }
      out_ << '\n';
    }
  }

private:
  void line(int depth, const std::string& text) {
    out_ << std::string(2 * depth, ' ') << text << '\n';
  }
  // Six decimals; values that round to zero print as 0.000000, not -0.000000.
  static double tidy(double v) { return std::abs(v) < 5e-7 ? 0.0 : v; }
  void offset(int depth, const Vec3& v) {
    char buf[128];
    std::snprintf(buf, sizeof buf, "OFFSET %.6f %.6f %.6f", tidy(v.x), tidy(v.y), tidy(v.z));
    line(depth, buf);
  }
  void number(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, " %.6f", tidy(v));
    out_ << buf;
  }

  // One hand's columns: wrist position, then every joint's rotation in Joint order; with a
  // forearm's elbow, first the forearm's position and rotation, the wrist's then relative to it.
  void hand_channels(HandSide side, const HandSkeleton& hand, const Pose& pose,
                     std::array<Vec3, kJointCount>& previous, const Vec3* forearm_elbow,
                     Vec3& previous_forearm) {
    const int s = static_cast<int>(side);
    EngineLocalPose local = engine_local_pose(forward_kinematics(hand, pose), offsets_[s], side);
    const double u = options_.bvh_units_per_metre;
    if (forearm_elbow) {
      const detail::ForearmLocal f =
          detail::forearm_local(*forearm_elbow, local.translation[wrist], local.rotation[wrist]);
      number(f.elbow.x * u), number(f.elbow.y * u), number(f.elbow.z * u);
      previous_forearm = continuous_euler(f.rotation, previous_forearm);
      for (int i = 0; i < 3; ++i) number(previous_forearm[i] * kRadToDeg);
      local.translation[wrist] = f.wrist_translation;
      local.rotation[wrist] = f.wrist_rotation;
    }
    const Vec3 w = local.translation[wrist] * u;
    number(w.x), number(w.y), number(w.z);
    for (int j = 0; j < kJointCount; ++j) {
      previous[j] = continuous_euler(local.rotation[j], previous[j]);
      for (int i = 0; i < 3; ++i) number(previous[j][i] * kRadToDeg);
    }
  }

  void end_site(int depth, const Vec3& offset_from_joint) {
    line(depth, "End Site");
    line(depth, "{");
    offset(depth + 1, offset_from_joint);
    line(depth, "}");
  }

  // Joints are written depth-first in Joint order, which is also the MOTION column order; the
  // plectrum follows the picking hand's fingers.
  void joint(HandSide side, int j, int depth) {
    const int s = static_cast<int>(side);
    line(depth, std::string("JOINT ") + joint_name(j, options_.naming, side));
    line(depth, "{");
    offset(depth + 1, offsets_[s][j] * options_.bvh_units_per_metre);
    line(depth + 1, j == wrist ? "CHANNELS 6 Xposition Yposition Zposition Xrotation Yrotation "
                                 "Zrotation"
                               : "CHANNELS 3 Xrotation Yrotation Zrotation");
    bool leaf = true;
    for (int c = j + 1; c < kJointCount; ++c)
      if (kParent[c] == j) joint(side, c, depth + 1), leaf = false;
    // The fingertip pad's far end: the tip joint is the pad centre (hand.hpp).
    if (leaf) end_site(depth + 1, Vec3(pad_end_, 0, 0));
    if (j == wrist && side == HandSide::picking && picking_->plectrum) {
      const double u = options_.bvh_units_per_metre;
      line(depth + 1, std::string("JOINT ") + kPlectrumName);
      line(depth + 1, "{");
      offset(depth + 2, picking_->plectrum_grip * u);
      line(depth + 2, "CHANNELS 3 Xrotation Yrotation Zrotation");
      end_site(depth + 2, (picking_->plectrum_tip - picking_->plectrum_grip) * u);
      line(depth + 1, "}");
    }
    line(depth, "}");
  }

  std::ostream& out_;
  const AnimationExportOptions& options_;
  const PickingTrack* picking_;
  std::array<std::array<Vec3, kJointCount>, 2> offsets_; // per HandSide
  double pad_end_;
  bool forearm_; // the picking hand's wrist hangs from its forearm
};

} // namespace

void write_bvh(std::ostream& out, const std::vector<Pose>& poses, double fps,
               const HandSkeleton& hand, const AnimationExportOptions& options,
               const PickingTrack* picking) {
  detail::check_animation_input(poses, fps, "write_bvh");
  detail::check_picking_track(poses, fps, picking, "write_bvh");
  if (!(options.bvh_units_per_metre > 0) || !std::isfinite(options.bvh_units_per_metre))
    throw std::invalid_argument("write_bvh: bvh_units_per_metre must be a positive number");
  BvhWriter writer(out, hand, options, picking);
  writer.hierarchy();
  writer.motion(poses, fps, hand);
}

} // namespace frethand::io
