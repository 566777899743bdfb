#include <frethand/eval/metrics.hpp>
#include <frethand/io/export.hpp>

#include <cstdio>

namespace frethand::io {

void write_csv_header(std::ostream& out) {
  static const char* pose_names[kPoseSize] = {
      "wrist_x",      "wrist_y",     "wrist_z",      "wrist_rx",     "wrist_ry",     "wrist_rz",
      "thumb_cmc_x",  "thumb_cmc_y", "thumb_cmc_z",  "thumb_pip",    "thumb_dip",    "index_mcp_x",
      "index_mcp_y",  "index_mcp_z", "index_pip",    "index_dip",    "middle_mcp_x", "middle_mcp_y",
      "middle_mcp_z", "middle_pip",  "middle_dip",   "ring_mcp_x",   "ring_mcp_y",   "ring_mcp_z",
      "ring_pip",     "ring_dip",    "little_mcp_x", "little_mcp_y", "little_mcp_z", "little_pip",
      "little_dip"};
  static const char* finger_names[kFingerCount] = {"index", "middle", "ring", "little"};
  out << "time";
  for (const char* n : pose_names) out << ',' << n;
  for (const char* f : finger_names)
    out << ',' << f << "_tip_x," << f << "_tip_y," << f << "_tip_z";
  for (int s = 1; s <= kGoalStrings; ++s) out << ",goal_s" << s;
  for (int s = 1; s <= kGoalStrings; ++s) out << ",contact_s" << s;
  for (int s = 1; s <= kGoalStrings; ++s) out << ",goal_finger_s" << s;
  out << ",hand_position\n";
}

void write_csv_row(std::ostream& out, double time, const Pose& pose, const FretSet& goals,
                   const GoalFingers& fingers, const Fretboard& board, const HandSkeleton& hand) {
  char buf[32];
  const auto num = [&](double v) {
    std::snprintf(buf, sizeof buf, "%.7g", v);
    out << ',' << buf;
  };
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
  out << ',' << fingers.position << '\n';
}

void write_csv(std::ostream& out, const std::vector<Pose>& poses, double fps, const Score& score,
               const Fretboard& board, const HandSkeleton& hand) {
  write_csv_header(out);
  const Fingering fingering = plan_fingering(score);
  const GoalTrack goals(score, fps, 0.0, &fingering);
  for (std::size_t k = 0; k < poses.size(); ++k)
    write_csv_row(out, static_cast<double>(k) / fps, poses[k], goals.at(k), goals.fingers_at(k),
                  board, hand);
}

} // namespace frethand::io
