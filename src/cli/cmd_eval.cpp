// `frethand eval FILE [options] --json`: the paper's note accuracy (§6.2, metrics.hpp) of a
// performance, with joint-limit violations, the deepest finger penetration into the neck, the
// realism statistics (realism.hpp: hover, position shifts, filtered wrist jerk), the notes the
// fingering planner cannot finger, and the picking hand's pluck accuracy (eval/pluck.hpp; the
// procedural picking performer, --picking pick|fingers|auto).
#include "performance.hpp"

#include <frethand/eval/metrics.hpp>
#include <frethand/eval/pluck.hpp>
#include <frethand/eval/realism.hpp>
#include <frethand/perform/picking.hpp>
#include <frethand/plan/fingering.hpp>

#include <algorithm>
#include <cstdio>
#include <vector>

namespace {

// Notes the fingering planner cannot finger with the notes beside them (fingering.hpp), each
// track planned on its own: a tab's tracks are different players.
std::size_t unplayable_notes(const frethand::Score& score) {
  std::vector<int> tracks;
  for (const frethand::Note& n : score.notes)
    if (std::find(tracks.begin(), tracks.end(), n.track) == tracks.end()) tracks.push_back(n.track);
  std::size_t count = 0;
  for (int track : tracks) {
    frethand::Score part = score;
    part.notes.clear();
    for (const frethand::Note& n : score.notes)
      if (n.track == track) part.notes.push_back(n);
    count += frethand::plan_fingering(part).unplayable.size();
  }
  return count;
}

// The picking hand's performance of the take's score and what the pluck metric makes of it.
struct PickingEvaluation {
  frethand::PickingMode mode = frethand::PickingMode::pick;
  frethand::PluckResult pluck;
  int joint_limit_violations = 0;
};

PickingEvaluation evaluate_picking(const frethand::cli::PerformedTake& take,
                                   frethand::PickingMode mode) {
  frethand::PickingOptions po;
  po.mode = mode;
  po.fps = take.fps;
  const frethand::PickingPerformance perf =
      frethand::perform_picking(take.score, take.board, take.hand, po);
  PickingEvaluation e;
  e.mode = perf.mode;
  e.pluck = frethand::evaluate_plucks(perf.frames, take.fps, take.score, take.board, take.hand);
  const frethand::JointLimits limits = frethand::picking_hand_limits(take.board);
  for (const frethand::Pose& p : perf.poses)
    e.joint_limit_violations += frethand::count_limit_violations(p, limits);
  return e;
}

int run_eval(const frethand::cli::Args& args) {
  using namespace frethand::cli;
  PerformOptions opt;
  bool help = false;
  if (const int rc = parse_perform_options(args, "eval", opt, help); rc != kExitOk || help) {
    if (help)
      std::printf("usage: frethand eval FILE [options] [--json]\n%s%s", kPerformOptionsUsage,
                  kPlacementUsage);
    return rc;
  }
  PerformedTake take;
  if (const int rc = perform(opt, take); rc != kExitOk) return rc;
  const PickingEvaluation picked = evaluate_picking(take, opt.picking);
  const frethand::PluckResult& pl = picked.pluck;
  const frethand::EvaluationResult r = frethand::evaluate_poses(
      take.poses, take.fps, take.score, take.board, take.hand, frethand::table2_limits());
  const frethand::RealismResult m = frethand::measure_pose_realism(take.poses, take.fps, take.hand);
  const auto& a = r.accuracy;
  const std::size_t unplayable = unplayable_notes(take.score);
  if (opt.json) {
    std::printf("{\"unplayable_notes\":%zu,", unplayable);
    std::printf("\"precision\":%.6f,\"recall\":%.6f,\"f1\":%.6f,\"frames\":%zu,\"joint_limit_"
                "violations\":%d,"
                "\"max_penetration_mm\":%.4f,\"wrist_jerk\":%.4f,\"micro_precision\":%.6f,\"micro_"
                "recall\":%.6f,"
                "\"micro_f1\":%.6f,",
                a.precision(), a.recall(), a.f1(), r.frames, r.joint_limit_violations,
                r.max_penetration * 1000, r.wrist_jerk, a.micro_precision(), a.micro_recall(),
                a.micro_f1());
    // Nine significant digits: enough to compare with the reference implementation offline.
    const auto fingers = [](const std::array<double, frethand::kFingerCount>& v) {
      std::printf("[%.9g,%.9g,%.9g,%.9g]", v[0], v[1], v[2], v[3]);
    };
    std::printf(
        "\"realism\":{\"hover_median_mm\":%.9g,\"hover_p90_mm\":%.9g,\"shifts\":%zu,"
        "\"shift_median_s\":%.9g,\"shift_peak_speed_m_s\":%.9g,\"wrist_jerk_filtered\":%.9g,"
        "\"filtered\":%s,\"hover_median_finger_mm\":",
        m.hover_median_mm, m.hover_p90_mm, m.shifts, m.shift_median_s, m.shift_peak_speed_m_s,
        m.wrist_jerk_filtered, m.filtered ? "true" : "false");
    fingers(m.hover_median_finger_mm);
    std::printf(",\"hover_p90_finger_mm\":");
    fingers(m.hover_p90_finger_mm);
    std::printf(
        "},\"pluck\":{\"mode\":\"%s\",\"precision\":%.6f,\"recall\":%.6f,\"f1\":%.6f,"
        "\"timing_p90_ms\":%.4f,\"plucks\":%zu,\"events\":%zu,\"joint_limit_violations\":%d,"
        "\"max_string_intrusion_mm\":%.4f,\"max_body_intrusion_mm\":%.4f}}\n",
        frethand::picking_mode_name(picked.mode), pl.precision, pl.recall, pl.f1, pl.timing_p90_ms,
        pl.targets, pl.events, picked.joint_limit_violations, pl.max_string_intrusion * 1000,
        pl.max_body_intrusion * 1000);
  } else {
    std::printf("%s: %zu frames, P %.3f R %.3f F1 %.3f (micro F1 %.3f), %d limit violations, "
                "max penetration %.2f mm, wrist jerk %.1f m/s^3\n",
                opt.file.c_str(), r.frames, a.precision(), a.recall(), a.f1(), a.micro_f1(),
                r.joint_limit_violations, r.max_penetration * 1000, r.wrist_jerk);
    if (unplayable)
      std::printf("%zu notes cannot be fingered with the notes beside them\n", unplayable);
    std::printf("realism: hover %.1f / %.1f mm (median / p90, mean of the fingers), %zu position "
                "shifts (median %.2f s, peak %.2f m/s), filtered wrist jerk %.1f m/s^3%s\n",
                m.hover_median_mm, m.hover_p90_mm, m.shifts, m.shift_median_s,
                m.shift_peak_speed_m_s, m.wrist_jerk_filtered,
                m.filtered ? "" : " (take too short to filter)");
    std::printf("plucks (%s): P %.3f R %.3f F1 %.3f of %zu, timing p90 %.1f ms; picking hand: %d "
                "limit violations, %.2f mm into a string, %.2f mm into the body\n",
                frethand::picking_mode_name(picked.mode), pl.precision, pl.recall, pl.f1,
                pl.targets, pl.timing_p90_ms, picked.joint_limit_violations,
                pl.max_string_intrusion * 1000, pl.max_body_intrusion * 1000);
  }
  return kExitOk;
}

} // namespace

FRETHAND_COMMAND(eval, "note accuracy and realism of a performance (--json)", run_eval);
