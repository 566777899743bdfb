// The header-only runtime in one include: kinematics (core/), the score and its per-frame goals
// (plan/), the network (nn/), the performers with clamping and IK (perform/) and note accuracy
// (eval/). The offline training-data tools (data/) and the tab readers and exporters (io/, a
// compiled library: frethand::io) are included one by one where they are used.
#pragma once

#include <frethand/version.hpp>

#include <frethand/core/engine_skeleton.hpp>
#include <frethand/core/frames.hpp>
#include <frethand/core/fretboard.hpp>
#include <frethand/core/guitar_body.hpp>
#include <frethand/core/hand.hpp>
#include <frethand/core/hand_mesh.hpp>
#include <frethand/core/picking_hand.hpp>
#include <frethand/core/rotation.hpp>
#include <frethand/core/tuning.hpp>
#include <frethand/eval/metrics.hpp>
#include <frethand/eval/pluck.hpp>
#include <frethand/nn/model.hpp>
#include <frethand/nn/model_file.hpp>
#include <frethand/perform/ik.hpp>
#include <frethand/perform/ik_refine.hpp>
#include <frethand/perform/initial_pose.hpp>
#include <frethand/perform/live_picking.hpp>
#include <frethand/perform/neck_clearance.hpp>
#include <frethand/perform/picking.hpp>
#include <frethand/perform/procedural.hpp>
#include <frethand/perform/synthesizer.hpp>
#include <frethand/plan/fingering.hpp>
#include <frethand/plan/goals.hpp>
#include <frethand/plan/live_fingering.hpp>
#include <frethand/plan/score.hpp>
