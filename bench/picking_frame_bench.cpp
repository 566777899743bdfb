// The picking hand's frame next to the fretting hand's: Synthesizer::step with IK (the shipped
// Baseline on a looping G major scale), then the same step followed by the picking hand's frame
// (PickingHand::frame, the pose the exporters take) with the plectrum and with the fingers, all in
// one run so that the ratio compares like with like. Names: picking/step, picking/step+pick,
// picking/step+fingers, the picking frames alone: picking/frame/pick, picking/frame/fingers, and
// with what the metric, the exporters and the C ABI read of them (RightHandFrame: the joints,
// the forearm's placement): picking/frame+seen/pick, picking/frame+seen/fingers.
#include <frethand/data/repertoire.hpp>
#include <frethand/perform/initial_pose.hpp>
#include <frethand/perform/picking.hpp>
#include <frethand/perform/synthesizer.hpp>

#include "shipped_baseline.hpp"

#include <benchmark/benchmark.h>

#include <optional>
#include <string>

namespace {

namespace rep = frethand::repertoire;

frethand::Score g_major_scale() {
  std::vector<rep::Event> events;
  const int key = rep::key_from_name("G");
  rep::append_single_notes(
      events,
      rep::up_and_down(rep::major_scale_in_position(key, rep::first_scale_position(key, 2), 2)),
      0.5);
  return rep::make_score(events, 120);
}

// Steps the shipped Baseline over the scale, scheduled a loop ahead, and after each step the
// picking hand's frame of the same time (looping with the scale) when `picking` is given.
void step_and_pick(benchmark::State& state, std::optional<frethand::PickingMode> picking) {
  const frethand::Model& model = shipped_baseline();
  const frethand::Score score = g_major_scale();
  const frethand::Fretboard board;
  const frethand::HandSkeleton hand = frethand::HandSkeleton::from_hand_length();
  frethand::SynthesizerOptions opt;
  opt.note_capacity = 1024;
  frethand::Synthesizer synth(model, board, hand, opt);
  synth.start(frethand::initial_pose(score, board, hand));
  frethand::PickingOptions po;
  po.mode = picking.value_or(frethand::PickingMode::pick);
  const frethand::PickingHand picker(score, board, hand, po);
  const double loop = score.end_time() + 0.5;
  const auto loop_frames = static_cast<std::size_t>(loop * opt.fps);
  double scheduled = 0; // notes are scheduled up to a loop ahead of the frame stepped
  frethand::Pose right{};
  for (auto _ : state) {
    const std::size_t k = synth.frame_index();
    if (scheduled < static_cast<double>(k) / opt.fps + loop) {
      state.PauseTiming();
      for (frethand::Note n : score.notes) {
        n.onset += scheduled;
        synth.schedule(n);
      }
      scheduled += loop;
      state.ResumeTiming();
    }
    benchmark::DoNotOptimize(synth.step());
    if (picking) {
      picker.frame(k % std::min(loop_frames, picker.frame_count()), right);
      benchmark::DoNotOptimize(right);
    }
  }
}

void picking_frame(benchmark::State& state, frethand::PickingMode mode, bool seen) {
  const frethand::Score score = g_major_scale();
  const frethand::Fretboard board;
  const frethand::HandSkeleton hand = frethand::HandSkeleton::from_hand_length();
  frethand::PickingOptions po;
  po.mode = mode;
  const frethand::PickingHand picker(score, board, hand, po);
  frethand::Pose pose{};
  frethand::RightHandFrame frame;
  std::size_t k = 0;
  for (auto _ : state) {
    picker.frame(k, pose, seen ? &frame : nullptr);
    benchmark::DoNotOptimize(pose);
    benchmark::DoNotOptimize(frame);
    k = k + 1 == picker.frame_count() ? 0 : k + 1;
  }
}

} // namespace

BENCHMARK_CAPTURE(step_and_pick, step, std::nullopt)->Name("picking/step");
BENCHMARK_CAPTURE(step_and_pick, pick, frethand::PickingMode::pick)->Name("picking/step+pick");
BENCHMARK_CAPTURE(step_and_pick, fingers, frethand::PickingMode::fingers)
    ->Name("picking/step+fingers");
BENCHMARK_CAPTURE(picking_frame, pick, frethand::PickingMode::pick, false)
    ->Name("picking/frame/pick");
BENCHMARK_CAPTURE(picking_frame, fingers, frethand::PickingMode::fingers, false)
    ->Name("picking/frame/fingers");
BENCHMARK_CAPTURE(picking_frame, pick_seen, frethand::PickingMode::pick, true)
    ->Name("picking/frame+seen/pick");
BENCHMARK_CAPTURE(picking_frame, fingers_seen, frethand::PickingMode::fingers, true)
    ->Name("picking/frame+seen/fingers");

BENCHMARK_MAIN();
