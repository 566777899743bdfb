// The hand as engines see it: joint names (ours, Unity Humanoid, UE5 Manny, Mixamo) and the
// skeleton in a right-handed, physically correct frame. Shared by the BVH and glTF exporters and
// the C ABI; docs/skeleton.md is the user-facing description.
//
// Mirror at the border (hand.hpp, top comment): the fretboard frame of docs/architecture.md §3 is
// physically a mirror image of a right-handed frame, so every joint quantity is reflected once by
// M = diag(1, 1, -1): positions p' = M p, rotations R' = M R M (a proper rotation again). The
// engine frame is then x across the neck (string 1 -> 6), y up from the board, z from the bridge
// towards the nut; joint frames become x along the bone (distal), y palmar, z = x * y (ulnar),
// which is a real left hand. For an Euler XYZ rotation, M R(a, b, c) M = R(-a, -b, c).
#pragma once

#include <frethand/core/hand.hpp>

#include <array>
#include <string_view>

namespace frethand {

// Joint-name sets for the exporters' and CLI's --skeleton option.
enum class SkeletonNaming { frethand = 0, unity, ue5, mixamo };
constexpr int kSkeletonNamingCount = 4;

// The exporters' root joint: the fretboard (neck) frame itself, at the origin.
constexpr const char* kNeckJointName = "neck";

// Names per naming and joint (hand.hpp's Joint order). Joints an engine's standard skeleton lacks
// (fingertips in Unity Humanoid and UE5 Manny) get a descriptive name in that engine's style; the
// engines keep such extra bones as plain transforms. docs/skeleton.md has the full table.
constexpr const char* kJointNames[kSkeletonNamingCount][kJointCount] = {
    {"wrist",      "thumb_cmc",  "thumb_mcp", "thumb_ip",   "thumb_tip",  "index_mcp",
     "index_pip",  "index_dip",  "index_tip", "middle_mcp", "middle_pip", "middle_dip",
     "middle_tip", "ring_mcp",   "ring_pip",  "ring_dip",   "ring_tip",   "little_mcp",
     "little_pip", "little_dip", "little_tip"},
    // Unity HumanBodyBones (Left*): Proximal/Intermediate/Distal sit at MCP/PIP/DIP, the thumb's
    // at CMC/MCP/IP.
    {"LeftHand",      "LeftThumbProximal",  "LeftThumbIntermediate",  "LeftThumbDistal",
     "LeftThumbTip",  "LeftIndexProximal",  "LeftIndexIntermediate",  "LeftIndexDistal",
     "LeftIndexTip",  "LeftMiddleProximal", "LeftMiddleIntermediate", "LeftMiddleDistal",
     "LeftMiddleTip", "LeftRingProximal",   "LeftRingIntermediate",   "LeftRingDistal",
     "LeftRingTip",   "LeftLittleProximal", "LeftLittleIntermediate", "LeftLittleDistal",
     "LeftLittleTip"},
    // UE5 Manny: <digit>_01_l .. _03_l; Manny's *_metacarpal_l bones have no frethand joint (the
    // palm is rigid, paper Figure 5) and keep their reference pose.
    {"hand_l",       "thumb_01_l", "thumb_02_l",  "thumb_03_l",  "thumb_tip_l", "index_01_l",
     "index_02_l",   "index_03_l", "index_tip_l", "middle_01_l", "middle_02_l", "middle_03_l",
     "middle_tip_l", "ring_01_l",  "ring_02_l",   "ring_03_l",   "ring_tip_l",  "pinky_01_l",
     "pinky_02_l",   "pinky_03_l", "pinky_tip_l"},
    // Mixamo (without the "mixamorig:" prefix of its downloads): ...1..3 and the ...4 end bone.
    {"LeftHand",        "LeftHandThumb1",  "LeftHandThumb2",  "LeftHandThumb3", "LeftHandThumb4",
     "LeftHandIndex1",  "LeftHandIndex2",  "LeftHandIndex3",  "LeftHandIndex4", "LeftHandMiddle1",
     "LeftHandMiddle2", "LeftHandMiddle3", "LeftHandMiddle4", "LeftHandRing1",  "LeftHandRing2",
     "LeftHandRing3",   "LeftHandRing4",   "LeftHandPinky1",  "LeftHandPinky2", "LeftHandPinky3",
     "LeftHandPinky4"}};

// The picking (right) hand's names (picking_hand.hpp): the same joints, each engine's right-side
// names; frethand's own take the suffix "_r". The two hands share one export under one root.
constexpr const char* kPickingJointNames[kSkeletonNamingCount][kJointCount] = {
    {"wrist_r",      "thumb_cmc_r",  "thumb_mcp_r", "thumb_ip_r",   "thumb_tip_r",  "index_mcp_r",
     "index_pip_r",  "index_dip_r",  "index_tip_r", "middle_mcp_r", "middle_pip_r", "middle_dip_r",
     "middle_tip_r", "ring_mcp_r",   "ring_pip_r",  "ring_dip_r",   "ring_tip_r",   "little_mcp_r",
     "little_pip_r", "little_dip_r", "little_tip_r"},
    {"RightHand",      "RightThumbProximal",  "RightThumbIntermediate",  "RightThumbDistal",
     "RightThumbTip",  "RightIndexProximal",  "RightIndexIntermediate",  "RightIndexDistal",
     "RightIndexTip",  "RightMiddleProximal", "RightMiddleIntermediate", "RightMiddleDistal",
     "RightMiddleTip", "RightRingProximal",   "RightRingIntermediate",   "RightRingDistal",
     "RightRingTip",   "RightLittleProximal", "RightLittleIntermediate", "RightLittleDistal",
     "RightLittleTip"},
    {"hand_r",       "thumb_01_r", "thumb_02_r",  "thumb_03_r",  "thumb_tip_r", "index_01_r",
     "index_02_r",   "index_03_r", "index_tip_r", "middle_01_r", "middle_02_r", "middle_03_r",
     "middle_tip_r", "ring_01_r",  "ring_02_r",   "ring_03_r",   "ring_tip_r",  "pinky_01_r",
     "pinky_02_r",   "pinky_03_r", "pinky_tip_r"},
    {"RightHand",        "RightHandThumb1",  "RightHandThumb2",  "RightHandThumb3",
     "RightHandThumb4",  "RightHandIndex1",  "RightHandIndex2",  "RightHandIndex3",
     "RightHandIndex4",  "RightHandMiddle1", "RightHandMiddle2", "RightHandMiddle3",
     "RightHandMiddle4", "RightHandRing1",   "RightHandRing2",   "RightHandRing3",
     "RightHandRing4",   "RightHandPinky1",  "RightHandPinky2",  "RightHandPinky3",
     "RightHandPinky4"}};

// The plectrum's node or joint in a two-hand export (a child of the picking hand's wrist).
constexpr const char* kPlectrumName = "plectrum";

// The picking hand's forearm (picking_hand.hpp), its wrist's parent in a two-hand export, per
// naming: frethand, Unity HumanBodyBones, UE5 Manny, Mixamo.
constexpr const char* kForearmNames[kSkeletonNamingCount] = {"forearm_r", "RightLowerArm",
                                                             "lowerarm_r", "RightForeArm"};

// The forearm bone's frame in the engine frame: x along the bone from the elbow to the wrist,
// y as near the engine's up as that allows, z = x * y.
inline Mat3 forearm_rotation(const Vec3& elbow, const Vec3& wrist_position) {
  const Vec3 along = glm::normalize(wrist_position - elbow);
  const Vec3 up = glm::normalize(Vec3(0, 1, 0) - along * along.y);
  return Mat3(along, up, glm::cross(along, up));
}

// Which hand a joint belongs to. The fretting hand's FK lives in the fretboard frame and is
// mirrored into the engine frame; the picking hand's lives in the picking frame, which is the
// engine frame already (picking_hand.hpp), so its transforms are written as they are.
enum class HandSide { fretting = 0, picking };

constexpr const char* kSkeletonNamingNames[kSkeletonNamingCount] = {"frethand", "unity", "ue5",
                                                                    "mixamo"};

inline const char* joint_name(int joint, SkeletonNaming naming,
                              HandSide side = HandSide::fretting) {
  return (side == HandSide::fretting ? kJointNames
                                     : kPickingJointNames)[static_cast<int>(naming)][joint];
}
inline const char* forearm_name(SkeletonNaming naming) {
  return kForearmNames[static_cast<int>(naming)];
}
inline const char* skeleton_naming_name(SkeletonNaming naming) {
  return kSkeletonNamingNames[static_cast<int>(naming)];
}
// "frethand", "unity", "ue5" or "mixamo"; false (out unchanged) for anything else.
inline bool parse_skeleton_naming(std::string_view text, SkeletonNaming& out) {
  for (int i = 0; i < kSkeletonNamingCount; ++i)
    if (text == kSkeletonNamingNames[i]) {
      out = static_cast<SkeletonNaming>(i);
      return true;
    }
  return false;
}

// The reflection M = diag(1, 1, -1) from the fretboard frame to the engine frame (and back).
inline Vec3 mirror_to_engine(const Vec3& p) { return Vec3(p.x, p.y, -p.z); }
inline Mat3 mirror_to_engine(const Mat3& r) {
  Mat3 m = r; // m[col][row]: negate row 2 and column 2 (the (2,2) entry twice, i.e. kept)
  for (int i = 0; i < 3; ++i) {
    m[i][2] = -m[i][2];
    m[2][i] = -m[2][i];
  }
  return m;
}

// Local transform of every joint relative to its parent in the engine frame; the wrist's parent
// is the neck root, so its translation is the wrist position and its rotation the hand frame.
struct EngineLocalPose {
  std::array<Vec3, kJointCount> translation{};
  std::array<Mat3, kJointCount> rotation{};
};

// A hand's joint quantities in the engine frame: mirrored for the fretting hand, as they are for
// the picking hand.
inline Vec3 to_engine_frame(const Vec3& v, HandSide side) {
  return side == HandSide::fretting ? mirror_to_engine(v) : v;
}
inline Mat3 to_engine_frame(const Mat3& r, HandSide side) {
  return side == HandSide::fretting ? mirror_to_engine(r) : r;
}

// Bone offsets (constant: the bones are rigid) in the parent joint's engine frame; the wrist's
// entry is zero (its translation is animated).
inline std::array<Vec3, kJointCount> engine_bone_offsets(const HandSkeleton& hand,
                                                         HandSide side = HandSide::fretting) {
  // Read the offsets off FK so that the exporters can never disagree with hand.hpp.
  const HandFrames f = forward_kinematics(hand, Pose{});
  std::array<Vec3, kJointCount> offset{};
  for (int j = 1; j < kJointCount; ++j) {
    const int p = kParent[j];
    offset[j] =
        to_engine_frame(glm::transpose(f.rotation[p]) * (f.position[j] - f.position[p]), side);
  }
  return offset;
}

// frames: hand.hpp's FK of the hand's pose (fretboard frame for the fretting hand, picking frame
// for the picking hand).
inline EngineLocalPose engine_local_pose(const HandFrames& frames,
                                         const std::array<Vec3, kJointCount>& offsets,
                                         HandSide side = HandSide::fretting) {
  EngineLocalPose out;
  out.translation = offsets;
  out.translation[wrist] = to_engine_frame(frames.position[wrist], side);
  for (int j = 0; j < kJointCount; ++j)
    out.rotation[j] = to_engine_frame(frames.local_rotation[j], side);
  return out;
}

} // namespace frethand
