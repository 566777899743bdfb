// The full frame a user pays for: Synthesizer::step = network forward + clamp + IK refinement
// (paper §5.5) + FK, batch 1, with the shipped Baseline on a looping G major scale, and the same
// without IK for the difference; the same on two-note chords, where the refinement works hardest
// (two fingers placed per frame, goals often beyond the predicted hand's reach), and on open and
// barre chords (up to four fingers placed, barres on one finger). Then many hands
// on a HandPool: 256 Synthesizers on the scale, each from its own point of the loop, stepped on
// 1 and 2 threads (hands per second of wall-clock time). Stable names: frame/full/batch:1,
// frame/full_no_ik/batch:1, pool/hands:256/threads:1, pool/hands:256/threads:2.
#include <frethand/data/repertoire.hpp>
#include <frethand/perform/hand_pool.hpp>
#include <frethand/perform/initial_pose.hpp>
#include <frethand/perform/synthesizer.hpp>

#include "shipped_baseline.hpp"

#include <benchmark/benchmark.h>

#include <string>

namespace {

namespace rep = frethand::repertoire;

enum class Piece { scale, two_note_chords, strummed_chords };

frethand::Score piece(Piece which) {
  std::vector<rep::Event> events;
  if (which == Piece::scale) {
    const int key = rep::key_from_name("G");
    rep::append_single_notes(
        events,
        rep::up_and_down(rep::major_scale_in_position(key, rep::first_scale_position(key, 2), 2)),
        0.5);
  } else if (which == Piece::two_note_chords) {
    frethand::Rng rng(3);
    events = rep::two_note_chords(rng, 24);
  } else {
    frethand::Rng rng(3);
    events = rep::chord_progression(rng, 12, false);
    const std::vector<rep::Event> barre = rep::chord_progression(rng, 12, true);
    events.insert(events.end(), barre.begin(), barre.end());
  }
  return rep::make_score(events, 120);
}

// Schedules the piece again and again, a loop ahead of the frames stepped (as live input would
// arrive); `phase` seconds into the loop at frame 0.
class LoopedPiece {
public:
  LoopedPiece(const frethand::Score& score, double phase)
      : score_(score), loop_(score.end_time() + 0.5), scheduled_(-phase) {}
  bool needs_notes(double t) const { return scheduled_ < t + loop_; }
  void schedule(frethand::Synthesizer& synth) {
    for (frethand::Note n : score_.notes) {
      n.onset += scheduled_;
      if (n.onset >= 0) synth.schedule(n);
    }
    scheduled_ += loop_;
  }

private:
  const frethand::Score& score_;
  double loop_, scheduled_;
};

frethand::SynthesizerOptions options(bool ik) {
  frethand::SynthesizerOptions opt;
  opt.ik = ik;
  opt.note_capacity = 1024;
  return opt;
}

void full_frame(benchmark::State& state, Piece which, bool ik) {
  const frethand::Model& model = shipped_baseline();
  const frethand::Score score = piece(which);
  const frethand::Fretboard board;
  const frethand::HandSkeleton hand = frethand::HandSkeleton::from_hand_length();
  const frethand::SynthesizerOptions opt = options(ik);
  frethand::Synthesizer synth(model, board, hand, opt);
  synth.start(frethand::initial_pose(score, board, hand));
  LoopedPiece notes(score, 0.0);
  for (auto _ : state) {
    const double t = static_cast<double>(synth.frame_index()) / opt.fps;
    if (notes.needs_notes(t)) {
      state.PauseTiming();
      notes.schedule(synth);
      state.ResumeTiming();
    }
    benchmark::DoNotOptimize(synth.step());
  }
  state.counters["macs"] = static_cast<double>(model.multiply_adds());
}

void pool(benchmark::State& state, int threads) {
  constexpr std::size_t kHands = 256;
  const frethand::Model& model = shipped_baseline();
  const frethand::Score score = piece(Piece::scale);
  const frethand::Fretboard board;
  const frethand::HandSkeleton hand = frethand::HandSkeleton::from_hand_length();
  const frethand::SynthesizerOptions opt = options(true);
  frethand::HandPool hands(model, board, hand, kHands, threads, opt);
  std::vector<LoopedPiece> notes;
  const double loop = score.end_time() + 0.5;
  for (std::size_t h = 0; h < kHands; ++h) {
    notes.emplace_back(score, loop * static_cast<double>(h) / kHands);
    hands.hand(h).start(frethand::initial_pose(score, board, hand));
  }
  for (auto _ : state) {
    const double t = static_cast<double>(hands.hand(0).frame_index()) / opt.fps;
    for (std::size_t h = 0; h < kHands; ++h)
      if (notes[h].needs_notes(t)) {
        state.PauseTiming();
        notes[h].schedule(hands.hand(h));
        state.ResumeTiming();
      }
    hands.step();
    benchmark::DoNotOptimize(hands.frame(0));
  }
  state.counters["hands_per_s"] = benchmark::Counter(static_cast<double>(kHands),
                                                     benchmark::Counter::kIsIterationInvariantRate);
}

} // namespace

BENCHMARK_CAPTURE(full_frame, ik, Piece::scale, true)->Name("frame/full/batch:1");
BENCHMARK_CAPTURE(full_frame, no_ik, Piece::scale, false)->Name("frame/full_no_ik/batch:1");
BENCHMARK_CAPTURE(full_frame, chords_ik, Piece::two_note_chords, true)
    ->Name("frame/full_chords/batch:1");
BENCHMARK_CAPTURE(full_frame, chords_no_ik, Piece::two_note_chords, false)
    ->Name("frame/full_chords_no_ik/batch:1");
BENCHMARK_CAPTURE(full_frame, strummed_ik, Piece::strummed_chords, true)
    ->Name("frame/full_strummed/batch:1");
BENCHMARK_CAPTURE(full_frame, strummed_no_ik, Piece::strummed_chords, false)
    ->Name("frame/full_strummed_no_ik/batch:1");
BENCHMARK_CAPTURE(pool, 1, 1)->Name("pool/hands:256/threads:1")->UseRealTime();
BENCHMARK_CAPTURE(pool, 2, 2)->Name("pool/hands:256/threads:2")->UseRealTime();
