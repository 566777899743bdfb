// Exporters (frethand::io): animation out of frethand. One function per format.
#pragma once

#include <frethand/core/engine_skeleton.hpp>
#include <frethand/core/fretboard.hpp>
#include <frethand/core/hand.hpp>
#include <frethand/plan/goals.hpp>
#include <frethand/plan/score.hpp>

#include <ostream>
#include <string>
#include <vector>

namespace frethand::io {

// The picking hand's forearm in one frame (picking frame, which is the engine frame): the elbow,
// where its bone starts, and where it crosses the body's edge (core/picking_hand.hpp).
struct ForearmFrame {
  Vec3 elbow{0.0};
  Vec3 contact{0.0};
};

// The picking (right) hand of a two-hand export (core/picking_hand.hpp, perform/picking.hpp): one
// pose a frame in the picking frame (the engine frame), as many frames as the fretting hand's,
// and the plectrum when it plays with one. The plectrum is a rigid body of the grip, so its grip
// centre and tip are constant in the wrist's frame.
struct PickingTrack {
  std::vector<Pose> poses;
  bool plectrum = false;
  Vec3 plectrum_grip{0.0}; // in the picking hand's wrist frame, metres
  Vec3 plectrum_tip{0.0};
  // The forearm per frame, or empty: no forearm. With it the exports add the forearm bone, rooted
  // at the elbow, as the wrist's parent.
  std::vector<ForearmFrame> forearm;
};

// CSV, one row per frame (header row first):
//   time | the 31 pose values (hand.hpp order) | fingertip pad centres of index..little (x,y,z)
//   | goal fret per string 1..6 (0 = none) | contacted fret per string 1..6 (metrics.hpp)
//   | finger the planner gave each goal, strings 1..6 (fingering.hpp; 0 = none) | the planner's
//   hand position (goals.hpp GoalFingers: the fret under the index finger)
// With a picking hand, after those: its 31 pose values (picking frame, columns "r_" + the left's
// names), the pad centres of thumb, index, middle and ring (fretboard frame, r_thumb_tip_x ..
// r_ring_tip_z), with a plectrum its tip (plectrum_tip_x, _y, _z; fretboard frame) and, with a
// forearm, its elbow (r_elbow_x, _y, _z) and its contact on the body's edge (r_forearm_contact_x,
// _y, _z; both fretboard frame).
void write_csv(std::ostream& out, const std::vector<Pose>& poses, double fps, const Score& score,
               const Fretboard& board, const HandSkeleton& hand,
               const PickingTrack* picking = nullptr);
// The same CSV a frame at a time, for streams (`frethand live`): the header row, then one row per
// frame from its pose, goal set and the planner's fingers for it (SynthFrame::goals and
// goal_fingers); with a picking hand (`picking`: its plectrum, poses unused) each row also gets
// that frame's `picking_pose`, and where `picking` has a forearm (forearm not empty) that frame's
// `forearm`.
void write_csv_header(std::ostream& out, const PickingTrack* picking = nullptr);
void write_csv_row(std::ostream& out, double time, const Pose& pose, const FretSet& goals,
                   const GoalFingers& fingers, const Fretboard& board, const HandSkeleton& hand,
                   const PickingTrack* picking = nullptr, const Pose* picking_pose = nullptr,
                   const ForearmFrame* forearm = nullptr);

// Options of the animation exporters (BVH, glTF). Both write the engine frame of
// engine_skeleton.hpp (the fretboard frame mirrored to a right-handed one) with a root joint
// "neck" at the origin; docs/skeleton.md describes hierarchy, rest pose, channels and markers.
struct AnimationExportOptions {
  SkeletonNaming naming = SkeletonNaming::frethand;
  // BVH: length unit, e.g. 100 for tools that expect centimetres.
  double bvh_units_per_metre = 1.0;
  // glTF: STEP instead of LINEAR samplers for the joints (markers are always STEP).
  bool gltf_step = false;
  bool gltf_hand_mesh = true;      // the skinned hand (core/hand_mesh.hpp)
  bool gltf_fretboard_mesh = true; // board, frets, strings; the neck's back, headstock, body
  bool gltf_markers = true;        // per-string goal and contact spheres, animated
};

// BVH: ROOT neck (6 channels, always zero), wrist (position + rotation), every other joint
// rotation only, Euler channels "Xrotation Yrotation Zrotation" in degrees. With a picking hand,
// its wrist is the neck's second child (its joints named per HandSide::picking), and its
// plectrum a joint under that wrist (three rotation channels, always zero; the End Site is the
// tip). Throws std::invalid_argument for fps <= 0, no poses, a non-finite pose value, or a
// picking track whose frame count differs.
void write_bvh(std::ostream& out, const std::vector<Pose>& poses, double fps,
               const HandSkeleton& hand, const AnimationExportOptions& options = {},
               const PickingTrack* picking = nullptr);

// glTF 2.0: PATH ending in .gltf (JSON + PATH's stem .bin beside it) or .glb (one binary file).
// Nodes + skin for the 21 joints, one animation (wrist translation, every joint's rotation, and
// the markers' translation/scale at the frame times). With a picking hand: its 21 joint nodes
// under the neck, their own skin and skinned mesh, their tracks, and a plectrum mesh node under
// its wrist. Throws std::invalid_argument for bad arguments (as write_bvh, or another extension)
// and std::runtime_error when a file cannot be written.
void write_gltf(const std::string& path, const std::vector<Pose>& poses, double fps,
                const Score& score, const Fretboard& board, const HandSkeleton& hand,
                const AnimationExportOptions& options = {}, const PickingTrack* picking = nullptr);

} // namespace frethand::io
