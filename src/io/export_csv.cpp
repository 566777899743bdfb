#include <frethand/core/picking_hand.hpp>
#include <frethand/eval/metrics.hpp>
#include <frethand/io/export.hpp>

#include <cstdio>
#include <stdexcept>
#include <string>

namespace frethand::io {

namespace {

const char* const pose_names[kPoseSize] = {
    "wrist_x",      "wrist_y",     "wrist_z",      "wrist_rx",     "wrist_ry",     "wrist_rz",
    "thumb_cmc_x",  "thumb_cmc_y", "thumb_cmc_z",  "thumb_pip",    "thumb_dip",    "index_mcp_x",
    "index_mcp_y",  "index_mcp_z", "index_pip",    "index_dip",    "middle_mcp_x", "middle_mcp_y",
    "middle_mcp_z", "middle_pip",  "middle_dip",   "ring_mcp_x",   "ring_mcp_y",   "ring_mcp_z",
    "ring_pip",     "ring_dip",    "little_mcp_x", "little_mcp_y", "little_mcp_z", "little_pip",
    "little_dip"};

void write_number(std::ostream& out, double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.7g", v);
  out << ',' << buf;
}

// The picking hand's columns, after the fretting hand's: pose, the pads that pluck, the plectrum.
constexpr Joint kPluckingPads[4] = {thumb_tip, index_tip, middle_tip, ring_tip};

void write_picking_header(std::ostream& out, const PickingTrack& picking) {
  for (const char* n : pose_names) out << ",r_" << n;
  for (Joint tip : kPluckingPads)
    for (const char* axis : {"_x", "_y", "_z"})
      out << ",r_" << joint_name(tip, SkeletonNaming::frethand) << axis;
  if (picking.plectrum) out << ",plectrum_tip_x,plectrum_tip_y,plectrum_tip_z";
  if (!picking.forearm.empty())
    out << ",r_elbow_x,r_elbow_y,r_elbow_z,r_forearm_contact_x,r_forearm_contact_y,"
           "r_forearm_contact_z";
}

// `forearm` is this frame's, read where the track has a forearm.
void write_picking_row(std::ostream& out, const Pose& pose, const ForearmFrame* forearm,
                       const PickingTrack& picking, const HandSkeleton& hand) {
  for (double v : pose) write_number(out, v);
  const HandFrames frames = picking_hand_frames(hand, pose);
  for (Joint tip : kPluckingPads)
    for (int i = 0; i < 3; ++i) write_number(out, frames.position[tip][i]);
  if (picking.plectrum) {
    // The tip is fixed in the wrist's frame; the wrist's frame is hand.hpp's FK in the picking
    // frame.
    const HandFrames own = forward_kinematics(hand, pose);
    const Vec3 tip =
        from_picking_frame(own.position[wrist] + own.rotation[wrist] * picking.plectrum_tip);
    for (int i = 0; i < 3; ++i) write_number(out, tip[i]);
  }
  if (picking.forearm.empty()) return;
  for (const Vec3& p : {forearm->elbow, forearm->contact}) {
    const Vec3 q = from_picking_frame(p);
    for (int i = 0; i < 3; ++i) write_number(out, q[i]);
  }
}

void write_fretting_header(std::ostream& out) {
  static const char* finger_names[kFingerCount] = {"index", "middle", "ring", "little"};
  out << "time";
  for (const char* n : pose_names) out << ',' << n;
  for (const char* f : finger_names)
    out << ',' << f << "_tip_x," << f << "_tip_y," << f << "_tip_z";
  for (int s = 1; s <= kGoalStrings; ++s) out << ",goal_s" << s;
  for (int s = 1; s <= kGoalStrings; ++s) out << ",contact_s" << s;
  for (int s = 1; s <= kGoalStrings; ++s) out << ",goal_finger_s" << s;
  out << ",hand_position";
}

// A fretting-hand row without its line end.
void write_fretting_row(std::ostream& out, double time, const Pose& pose, const FretSet& goals,
                        const GoalFingers& fingers, const Fretboard& board,
                        const HandSkeleton& hand) {
  char buf[32];
  const auto num = [&](double v) { write_number(out, v); };
  std::snprintf(buf, sizeof buf, "%.6f", time);
  out << buf;
  for (double v : pose) num(v);
  const HandFrames frames = forward_kinematics(hand, pose);
  for (int f = 1; f <= kFingerCount; ++f) {
    const Vec3 p = frames.position[fingertip_joint(f)];
    num(p.x), num(p.y), num(p.z);
  }
  const FretSet contacts = detect_contacts(frames, board, hand);
  for (int s = 0; s < kGoalStrings; ++s) out << ',' << goals.fret[s];
  for (int s = 0; s < kGoalStrings; ++s) out << ',' << contacts.fret[s];
  for (int s = 0; s < kGoalStrings; ++s) out << ',' << fingers.finger[s];
  out << ',' << fingers.position;
}

} // namespace

void write_csv_header(std::ostream& out, const PickingTrack* picking) {
  write_fretting_header(out);
  if (picking) write_picking_header(out, *picking);
  out << '\n';
}

void write_csv_row(std::ostream& out, double time, const Pose& pose, const FretSet& goals,
                   const GoalFingers& fingers, const Fretboard& board, const HandSkeleton& hand,
                   const PickingTrack* picking, const Pose* picking_pose,
                   const ForearmFrame* forearm) {
  if (picking && !picking_pose)
    throw std::invalid_argument("write_csv_row: a picking hand needs its pose");
  if (picking && !picking->forearm.empty() && !forearm)
    throw std::invalid_argument("write_csv_row: a picking hand with a forearm needs its forearm");
  write_fretting_row(out, time, pose, goals, fingers, board, hand);
  if (picking) write_picking_row(out, *picking_pose, forearm, *picking, hand);
  out << '\n';
}

void write_csv(std::ostream& out, const std::vector<Pose>& poses, double fps, const Score& score,
               const Fretboard& board, const HandSkeleton& hand, const PickingTrack* picking) {
  if (picking && picking->poses.size() != poses.size())
    throw std::invalid_argument("write_csv: the picking hand has " +
                                std::to_string(picking->poses.size()) +
                                " frames, the fretting hand " + std::to_string(poses.size()));
  if (picking && !picking->forearm.empty() && picking->forearm.size() != poses.size())
    throw std::invalid_argument("write_csv: the forearm has " +
                                std::to_string(picking->forearm.size()) +
                                " frames, the fretting hand " + std::to_string(poses.size()));
  write_fretting_header(out);
  if (picking) write_picking_header(out, *picking);
  out << '\n';
  const Fingering fingering = plan_fingering(score);
  const GoalTrack goals(score, fps, 0.0, &fingering);
  for (std::size_t k = 0; k < poses.size(); ++k) {
    write_fretting_row(out, static_cast<double>(k) / fps, poses[k], goals.at(k),
                       goals.fingers_at(k), board, hand);
    if (picking)
      write_picking_row(out, picking->poses[k],
                        picking->forearm.empty() ? nullptr : &picking->forearm[k], *picking, hand);
    out << '\n';
  }
}

} // namespace frethand::io
