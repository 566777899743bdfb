// The live fingering planner (plan/live_fingering.hpp) and the synthesizer's live notes: the
// whole-piece fingering when nothing is made final early, in any arrival order; agreement with
// it when the test takes arrive as live input; the time per note; no allocation. Pitch-only live
// notes: the places whole-piece string assignment gives, playable, without allocating. The live
// picking hand (perform/live_picking.hpp): the pluck metric on the notes as they were fed.
#include <frethand/data/repertoire.hpp>
#include <frethand/eval/pluck.hpp>
#include <frethand/perform/initial_pose.hpp>
#include <frethand/perform/live_picking.hpp>
#include <frethand/perform/synthesizer.hpp>
#include <frethand/plan/live_fingering.hpp>
#include <frethand/plan/string_assignment.hpp>
#ifdef FRETHAND_TEST_HAS_IO
#include <frethand/io/reader.hpp>
#endif

#include "counting_new.hpp"
#include "shipped_models.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <string>
#include <vector>

using namespace frethand;

namespace {

using test::shipped_model;

// The test split `frethand takes --split test --scale 1 --seed 2026` writes.
std::vector<repertoire::TakeSpec> test_takes() {
  repertoire::RepertoireOptions opt;
  opt.scale = 1;
  opt.seed = 2026;
  std::vector<repertoire::TakeSpec> out;
  for (repertoire::TakeSpec& take : repertoire::build_repertoire(opt))
    if (take.split == repertoire::Split::test) out.push_back(std::move(take));
  return out;
}

// The live planner's decision per score note (finger -9 where it gave none: no fretting goal).
struct LivePlan {
  std::vector<int> finger, position, string, fret;
  std::vector<double> event_onset;
  explicit LivePlan(std::size_t notes)
      : finger(notes, -9), position(notes, 0), string(notes, 0), fret(notes, 0),
        event_onset(notes) {}
  void operator()(const LiveDecision& d) {
    const auto i = static_cast<std::size_t>(d.id);
    finger[i] = d.finger, position[i] = d.position, event_onset[i] = d.onset;
    string[i] = d.string, fret[i] = d.fret;
  }
};

// Processor time of this single-threaded test: what a note costs, without the time other
// programs take the core for.
double cpu_seconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

// Feeds a score's notes to `live` as a synthesizer at `fps` meets them: before frame k every
// note whose first frame is before k + lead arrives, then the events that the frames
// k .. k + lookahead - 1 reach become final (Synthesizer::step). The worst time of one add or
// one frame's commits goes to `worst`.
LivePlan play_live(const Score& score, LiveFingering& live, std::size_t lead, std::size_t lookahead,
                   double fps, double& worst) {
  LivePlan plan(score.notes.size());
  std::size_t next = 0;
  const std::size_t frames = frame_count(score.end_time(), fps) + lead;
  for (std::size_t k = 0; k < frames; ++k) {
    for (; next < score.notes.size() && first_frame_at(score.notes[next].onset, fps) < k + lead;
         ++next) {
      const double t0 = cpu_seconds();
      live.add(score.notes[next], static_cast<int>(next), plan);
      worst = std::max(worst, cpu_seconds() - t0);
    }
    const double t0 = cpu_seconds();
    live.commit_before_frame(k + lookahead, fps, plan);
    worst = std::max(worst, cpu_seconds() - t0);
  }
  return plan;
}

// Steps `synth` `frames` times, scheduling each note of `score` (Synthesizer::schedule(note))
// live_lead() frames before its onset, and feeds `live` the same notes, its events made final
// as the synthesizer's steps make them; on_frame(k, frame) sees every frame. The worst time of
// one schedule goes to `worst`; returns how many notes the synthesizer refused.
template <class OnFrame>
std::size_t run_live_synthesizer(Synthesizer& synth, const Score& score, LiveFingering& live,
                                 LivePlan& plan, std::size_t frames, double& worst,
                                 OnFrame&& on_frame) {
  std::size_t next = 0, refused = 0;
  for (std::size_t k = 0; k < frames; ++k) {
    for (; next < score.notes.size() &&
           first_frame_at(score.notes[next].onset, synth.fps()) < k + synth.live_lead();
         ++next) {
      const double t0 = cpu_seconds();
      refused += !synth.schedule(score.notes[next]);
      worst = std::max(worst, cpu_seconds() - t0);
      live.add(score.notes[next], static_cast<int>(next), plan);
    }
    live.commit_before_frame(k + synth.lookahead_frames(), synth.fps(), plan);
    on_frame(k, synth.step());
  }
  return refused;
}

struct Agreement {
  std::size_t notes = 0, finger = 0, both = 0; // fretting goals; same finger; and same position
  void add(const Score& score, const Fingering& whole, const LivePlan& live) {
    for (std::size_t i = 0; i < score.notes.size(); ++i) {
      if (!score.notes[i].is_fretting_goal()) continue;
      ++notes;
      const bool same_finger = live.finger[i] == whole.finger_of_note[i];
      finger += same_finger;
      both += same_finger && live.position[i] == whole.position_of_note[i];
    }
  }
  double rate() const { return static_cast<double>(both) / static_cast<double>(notes); }
  double finger_rate() const { return static_cast<double>(finger) / static_cast<double>(notes); }
};

// A Fingering of the live decisions, as much of one as GoalTrack reads: per note its finger, per
// event its onset and hand position.
Fingering as_fingering(const Score& score, const LivePlan& live) {
  Fingering f;
  f.finger_of_note = live.finger;
  for (std::size_t i = 0; i < score.notes.size(); ++i) {
    if (live.position[i] <= 0) continue;
    if (f.events.empty() || f.events.back().onset != live.event_onset[i]) {
      f.events.emplace_back();
      f.events.back().onset = live.event_onset[i];
      f.events.back().position = live.position[i];
    }
  }
  return f;
}

} // namespace

TEST_CASE("with nothing final early, the live planner fingers as plan_fingering, in any order") {
  // Every note pending until the end, all candidates kept: the fixed-lag DP must be the whole
  // piece's Viterbi, chords arriving note by note. Fed with the events in reverse order (each
  // one inserted before the pending ones) it must give the same.
  std::size_t takes = 0, reversed = 0;
  for (const repertoire::TakeSpec& take : test_takes()) {
    const Score& score = take.score;
    const std::size_t events = detail::group_events(score).size();
    if (events > 300) continue;
    const Fingering whole = plan_fingering(score);
    LiveFingeringOptions opt;
    opt.window = events;
    opt.candidates = 1500; // more than any test-take event has (a six-note barre at one fret)
    LiveFingering live(opt);
    for (const bool reverse : {false, true}) {
      if (reverse && events > 150) continue;
      LivePlan plan(score.notes.size());
      std::vector<std::size_t> order(score.notes.size());
      for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
      if (reverse) // events last to first, each event's notes in their order
        std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
          return score.notes[a].onset > score.notes[b].onset + kSameOnset;
        });
      live.reset();
      for (std::size_t i : order) live.add(score.notes[i], static_cast<int>(i), plan);
      CHECK(live.pending() <= events);
      while (live.pending() > 0) live.commit(plan);
      Agreement a;
      a.add(score, whole, plan);
      INFO(take.name << (reverse ? " fed in reverse" : ""));
      CHECK(a.both == a.notes);
      reversed += reverse;
    }
    ++takes;
  }
  MESSAGE(takes << " test takes, " << reversed << " of them also fed in reverse");
  CHECK(takes >= 20);
  CHECK(reversed >= 10);
}

TEST_CASE("live notes: the whole piece's fingering on >= 90 % of the test takes' notes") {
  // The notes arrive as a live input feeds a synthesizer: live_lead() frames before their onset
  // (the network's look-ahead and live_planning), and an event is final once a step's look-ahead
  // reaches it. Agreement: the same finger and hand position as plan_fingering.
  const Fretboard board;
  const HandSkeleton hand = HandSkeleton::from_hand_length();
  const std::vector<repertoire::TakeSpec> takes = test_takes();
  for (const char* name : {"baseline.fhm", "notes_only.fhm"}) {
    const Model model = shipped_model(name);
    const SynthesizerOptions options;
    const Synthesizer synth(model, board, hand, options);
    const std::size_t lookahead = synth.lookahead_frames();
    Agreement planned, network_lead_only;
    double worst = 0;
    for (const repertoire::TakeSpec& take : takes) {
      const Fingering whole = plan_fingering(take.score);
      LiveFingering live(options.live);
      planned.add(take.score, whole,
                  play_live(take.score, live, synth.live_lead(), lookahead, options.fps, worst));
      live.reset();
      network_lead_only.add(take.score, whole,
                            play_live(take.score, live, lookahead, lookahead, options.fps, worst));
    }
    MESSAGE(std::string(name) << ": notes " << synth.live_lead()
                              << " frames ahead: finger and position " << planned.rate()
                              << " (finger " << planned.finger_rate() << "); only the " << lookahead
                              << " frames the network reads ahead: " << network_lead_only.rate()
                              << " (finger " << network_lead_only.finger_rate() << "), "
                              << planned.notes << " notes in " << takes.size()
                              << " takes; worst add or commit " << worst * 1e3 << " ms");
    CHECK(planned.notes > 3000);
#ifdef NDEBUG
    CHECK(worst < 1.0 / 60.0); // measured 0.2 ms (Release)
#endif
    CHECK(planned.rate() >= 0.90);
    // Seeing later notes is what the planning lead is for.
    CHECK(planned.rate() > network_lead_only.rate());
  }
}

TEST_CASE("the synthesizer plays the live planner's fingering, without allocating") {
  // A synthesizer fed live must give the network the goal features of a GoalTrack over the
  // planner's decisions (from the step that makes the first note final: before it, the frames
  // ahead of the first note carry its provisional hand position), and allocate nothing while
  // notes arrive and frames are stepped.
  const Model model = shipped_model("baseline.fhm");
  const Architecture& a = model.architecture();
  const Fretboard board;
  const HandSkeleton hand = HandSkeleton::from_hand_length();
  SynthesizerOptions so;
  so.ik = false;
  std::size_t checked = 0;
  double worst_schedule = 0;
  for (const repertoire::TakeSpec& take : test_takes()) {
    if (take.kind != "scale" && take.kind != "chords" && take.kind != "melody") continue;
    if (take.score.end_time() > 40 || checked >= 6) continue;
    const Score& score = take.score;
    Synthesizer synth(model, board, hand, so);
    LiveFingering live(so.live);
    LivePlan plan(score.notes.size());
    synth.start(initial_pose(score, board, hand));
    const std::size_t frames = frame_count(score.end_time(), so.fps) + 30;
    std::vector<std::vector<float>> inputs(frames);
    std::vector<GoalFingers> fingers(frames);
    for (auto& v : inputs) v.resize(synth.goal_inputs().size());
    const long before = counting_new::allocations.load();
    const std::size_t refused = run_live_synthesizer(
        synth, score, live, plan, frames, worst_schedule, [&](std::size_t k, const SynthFrame& f) {
          std::copy(synth.goal_inputs().begin(), synth.goal_inputs().end(), inputs[k].begin());
          fingers[k] = f.goal_fingers;
        });
    const long during = counting_new::allocations.load() - before;
    CHECK(during == 0);
    CHECK(refused == 0);
    const Fingering fingering = as_fingering(score, plan);
    const GoalTrack track(score, so.fps, 0.0, &fingering);
    const std::size_t first_final =
        std::max(first_frame_at(score.notes.front().onset, so.fps) + 1, synth.lookahead_frames()) -
        synth.lookahead_frames();
    std::vector<float> expected(static_cast<std::size_t>(a.goal_features));
    double worst = 0;
    int other_fingers = 0;
    for (std::size_t k = first_final; k < frames; ++k) {
      const GoalFingers want = track.fingers_at(k);
      other_fingers += want.finger != fingers[k].finger || want.position != fingers[k].position;
      for (int j = 0; j < a.n_goal_frames; ++j) {
        // The latest pass is for the frame network_lead() ahead of the one shown.
        track.frame_features(k + static_cast<std::size_t>(synth.network_lead() + j), board,
                             expected.data(), a.goal_encoding);
        for (int i = 0; i < a.goal_features; ++i)
          worst =
              std::max(worst, static_cast<double>(std::abs(
                                  expected[static_cast<std::size_t>(i)] -
                                  inputs[k][static_cast<std::size_t>(j * a.goal_features + i)])));
      }
    }
    INFO(take.name);
    CHECK(worst < 1e-6);
    CHECK(other_fingers == 0);
    ++checked;
  }
  MESSAGE(checked << " takes; worst Synthesizer::schedule(note) " << worst_schedule * 1e3 << " ms");
  CHECK(checked >= 4);
}

TEST_CASE("the live planner's worst note: a six-note chord at one fret, note by note") {
  // Thousands of fingerings, the cheapest `candidates` kept: the time of one note is one
  // enumeration of its event and candidates^2 transitions, whatever the window holds.
  LiveFingering live;
  int sink_calls = 0;
  const auto sink = [&](const LiveDecision&) { ++sink_calls; };
  double worst = 0;
  int refused = 0;
  const long before = counting_new::allocations.load();
  for (int chord = 0; chord < 60; ++chord)
    for (int s = 1; s <= 6; ++s) {
      Note n;
      n.string = s;
      n.fret = 3 + chord % 5;
      n.onset = 0.5 * chord;
      n.duration = 0.4;
      const double t0 = cpu_seconds();
      refused += !live.add(n, chord * 6 + s, sink);
      live.for_each_pending(sink);
      worst = std::max(worst, cpu_seconds() - t0);
    }
  // The same chords with their pitches only: every joint place of the six pitches is tried too.
  double worst_pitched = 0;
  live.reset();
  for (int chord = 0; chord < 60; ++chord)
    for (int s = 1; s <= 6; ++s) {
      Note n;
      n.string = 0;
      n.pitch = kStandardTuning[static_cast<std::size_t>(s - 1)] + 3 + chord % 5;
      n.onset = 0.5 * chord;
      n.duration = 0.4;
      const double t0 = cpu_seconds();
      refused += !live.add(n, chord * 6 + s, sink);
      live.for_each_pending(sink);
      worst_pitched = std::max(worst_pitched, cpu_seconds() - t0);
    }
  CHECK(counting_new::allocations.load() == before);
  CHECK(refused == 0);
  CHECK(sink_calls > 2 * 60 * 6);
  MESSAGE("worst note of six-note chords at one fret: " << worst * 1e3 << " ms; pitch only "
                                                        << worst_pitched * 1e3 << " ms");
#ifdef NDEBUG
  // Measured 1.0 ms of processor time (Release): a note costs less than a 60 fps frame.
  CHECK(worst < 1.0 / 60.0);
  CHECK(worst_pitched < 1.0 / 60.0);
#endif
}

TEST_CASE("late, unreachable and annotated live notes") {
  LiveFingeringOptions opt;
  opt.window = 2;
  LiveFingering live(opt);
  std::vector<LiveDecision> final;
  const auto sink = [&](const LiveDecision& d) { final.push_back(d); };
  final.reserve(16);
  Note n;
  n.string = 3;
  n.duration = 0.2;
  for (int i = 0; i < 3; ++i) { // the third makes the first final: the window holds two
    n.fret = 5 + 2 * i;
    n.onset = 1.0 + i;
    REQUIRE(live.add(n, i, sink));
  }
  REQUIRE(final.size() == 1);
  CHECK(final[0].id == 0);
  CHECK(live.pending() == 2);

  n.fret = 8; // at the final event's onset: its own cheapest fingering, the index at fret 8
  n.onset = 1.0;
  REQUIRE(live.add(n, 10, sink));
  REQUIRE(final.size() == 2);
  CHECK(final[1].id == 10);
  CHECK(final[1].finger == 1);
  CHECK(final[1].position == 8);

  n.fret = 25; // above the planner's highest fret: no finger
  n.onset = 5.0;
  REQUIRE(live.add(n, 11, sink));
  CHECK(final.back().id == 11);
  CHECK(final.back().finger == -1);
  CHECK(live.pending() == 2);

  n.fret = 7; // an annotated finger is kept
  n.finger = 4;
  n.onset = 6.0;
  REQUIRE(live.add(n, 12, sink)); // makes the event at 2 s final
  int annotated = -9;
  live.for_each_pending([&](const LiveDecision& d) {
    if (d.id == 12) annotated = d.finger;
  });
  CHECK(annotated == 4);

  n.fret = 0; // an open string is no fretting goal
  CHECK_FALSE(live.add(n, 13, sink));
}

namespace {

// The score with only its pitches: strings, frets and fingers removed, as a MIDI file gives it;
// Note::bar names the note's index, so that it can be found after assign_strings sorts.
Score pitches_only(const Score& tab) {
  Score out = tab;
  out.bars.clear();
  out.played_bars.clear();
  for (std::size_t i = 0; i < out.notes.size(); ++i) {
    Note& n = out.notes[i];
    if (n.pitch < 0) n.pitch = tab_pitch(tab, n);
    n.string = 0, n.fret = 0;
    n.finger.reset();
    n.bar = static_cast<int>(i);
  }
  return out;
}

// The test material: the test takes and, with the readers, the example tabs.
std::vector<std::pair<std::string, Score>> placement_material() {
  std::vector<std::pair<std::string, Score>> out;
  for (repertoire::TakeSpec& take : test_takes()) out.emplace_back(take.name, take.score);
#ifdef FRETHAND_TEST_HAS_IO
  for (const char* file : {"demo.txt", "scales/B_major.musicxml", "scales/Bb_major.musicxml",
                           "scales/E_major.musicxml", "scales/Eb_major.musicxml",
                           "scales/G_major.musicxml", "scales/Gb_major.musicxml"}) {
    Score s = io::read_score(std::string(FRETHAND_SOURCE_DIR "/examples/tabs/") + file);
    s.sort_notes();
    out.emplace_back(file, std::move(s));
  }
#endif
  return out;
}

} // namespace

TEST_CASE("pitch-only live notes: placed as whole-piece string assignment places them") {
  // Every note of the material arrives with its pitch only, live_lead() frames before its onset,
  // as a MIDI keyboard or file feeds the synthesizer. Its (string, fret) must be where
  // assign_strings over the whole piece puts it on most notes, each a place that sounds the
  // pitch, no two notes of one event on one string, and about as many notes placed.
  const Model model = shipped_model("baseline.fhm");
  const Fretboard board;
  const HandSkeleton hand = HandSkeleton::from_hand_length();
  const SynthesizerOptions options;
  const Synthesizer synth(model, board, hand, options); // for its leads
  std::size_t notes = 0, same = 0, live_unplaced = 0, whole_dropped = 0, pieces = 0;
  std::size_t wrong_pitch = 0, shared_string = 0, example_notes = 0, example_same = 0;
  double worst = 0;
  for (const auto& [name, tab] : placement_material()) {
    const Score pitched = pitches_only(tab);
    Score whole = pitched;
    const StringAssignmentReport report = assign_strings(whole);
    whole_dropped += report.dropped.size();
    std::vector<const Note*> placed(pitched.notes.size(), nullptr);
    for (const Note& n : whole.notes) placed[static_cast<std::size_t>(n.bar)] = &n;
    LiveFingeringOptions lo = options.live;
    lo.tuning = tab.tuning;
    LiveFingering live(lo);
    const LivePlan plan =
        play_live(pitched, live, synth.live_lead(), synth.lookahead_frames(), options.fps, worst);
    const bool example = name.find('.') != std::string::npos;
    for (std::size_t i = 0; i < pitched.notes.size(); ++i) {
      const Note& n = pitched.notes[i];
      if (plan.string[i] <= 0) {
        ++live_unplaced;
        continue;
      }
      wrong_pitch +=
          tab.tuning[static_cast<std::size_t>(plan.string[i] - 1)] + plan.fret[i] != n.pitch;
      for (std::size_t j = i + 1;
           j < pitched.notes.size() && pitched.notes[j].onset - n.onset <= kSameOnset; ++j)
        shared_string += plan.string[j] == plan.string[i];
      if (!placed[i]) continue;
      ++notes;
      const bool agrees = placed[i]->string == plan.string[i] && placed[i]->fret == plan.fret[i];
      same += agrees;
      example_notes += example;
      example_same += example && agrees;
    }
    ++pieces;
  }
  const double rate = static_cast<double>(same) / static_cast<double>(notes);
  MESSAGE(pieces << " pieces, " << notes << " notes placed by both: the whole piece's string "
                 << "and fret on " << rate * 100 << " % (examples " << example_same << " of "
                 << example_notes << "); live left " << live_unplaced
                 << " unplaced, assign_strings dropped " << whole_dropped
                 << "; worst add or commit " << worst * 1e3 << " ms");
  CHECK(pieces >= 20);
  CHECK(notes > 3000);
  CHECK(wrong_pitch == 0);
  CHECK(shared_string == 0);
  CHECK(live_unplaced <= whole_dropped + notes / 200);
  CHECK(rate >= 0.94); // measured 96.6 %
#ifdef NDEBUG
  CHECK(worst < 1.0 / 60.0); // measured 0.3-0.7 ms (Release, loaded machine)
#endif
}

TEST_CASE("the synthesizer places pitch-only live notes without allocating") {
  // Pitch-only notes through Synthesizer::schedule(note): the frames press where the live planner
  // places them (the goal sets of the tab those places make, from the first final note on), and
  // nothing allocates while notes arrive and frames are stepped.
  const Model model = shipped_model("baseline.fhm");
  const Fretboard board;
  const HandSkeleton hand = HandSkeleton::from_hand_length();
  SynthesizerOptions so;
  so.ik = false;
  std::size_t checked = 0, frames_checked = 0, other_goals = 0, pressed_frames = 0;
  double worst_schedule = 0;
  for (const repertoire::TakeSpec& take : test_takes()) {
    if (take.score.end_time() > 40 || checked >= 6) continue;
    const Score pitched = pitches_only(take.score);
    Synthesizer synth(model, board, hand, so);
    LiveFingering live(so.live);
    LivePlan plan(pitched.notes.size());
    synth.start(initial_pose(take.score, board, hand));
    const std::size_t frames = frame_count(pitched.end_time(), so.fps) + 30;
    std::vector<FretSet> goals(frames);
    const long before = counting_new::allocations.load();
    const std::size_t refused =
        run_live_synthesizer(synth, pitched, live, plan, frames, worst_schedule,
                             [&](std::size_t k, const SynthFrame& f) { goals[k] = f.goals; });
    CHECK(counting_new::allocations.load() - before == 0);
    CHECK(refused == 0);
    Score placed = take.score;
    for (std::size_t i = 0; i < placed.notes.size(); ++i)
      placed.notes[i].string = plan.string[i], placed.notes[i].fret = plan.fret[i];
    const GoalTrack track(placed, so.fps);
    const std::size_t first = first_frame_at(pitched.notes.front().onset, so.fps);
    for (std::size_t k = first; k < frames && k < track.frame_count(); ++k) {
      ++frames_checked;
      other_goals += goals[k].fret != track.at(k).fret;
      pressed_frames += !goals[k].empty();
    }
    ++checked;
  }
  MESSAGE(checked << " takes, " << frames_checked << " frames (" << pressed_frames
                  << " pressing); worst Synthesizer::schedule(pitch-only note) "
                  << worst_schedule * 1e3 << " ms");
  CHECK(checked >= 4);
  CHECK(other_goals == 0);
  CHECK(pressed_frames > frames_checked / 2);
}

TEST_CASE("pitch-only live notes: chords on distinct strings, unplaceable pitches, the capo") {
  LiveFingeringOptions opt;
  opt.capo = 2;
  LiveFingering live(opt);
  std::vector<LiveDecision> final;
  final.reserve(32);
  const auto sink = [&](const LiveDecision& d) { final.push_back(d); };
  Note n;
  n.string = 0;
  n.duration = 0.5;
  n.onset = 1.0;
  for (int pitch : {42, 49, 54, 58}) { // F#2 C#3 F#3 A#3, F# major, one note at a time
    n.pitch = pitch;
    REQUIRE(live.add(n, pitch, sink));
  }
  n.pitch = 41; // F2: below the capo's lowest string (E2 + 2)
  REQUIRE(live.add(n, 41, sink));
  REQUIRE(final.size() == 1);
  CHECK(final[0].id == 41);
  CHECK(final[0].string == 0);
  CHECK(final[0].finger == -1);
  while (live.pending() > 0) live.commit(sink);
  REQUIRE(final.size() == 5);
  unsigned strings = 0;
  for (std::size_t i = 1; i < final.size(); ++i) {
    const LiveDecision& d = final[i];
    REQUIRE(d.string >= 1);
    // Frets from the nut, as the hand presses them: the capo's open strings are 0, no finger.
    CHECK(kStandardTuning[static_cast<std::size_t>(d.string - 1)] + (d.fret ? d.fret : opt.capo) ==
          d.id);
    CHECK((d.fret == 0 || d.fret > opt.capo));
    CHECK((d.fret > 0) == (d.finger >= 1));
    if (d.id == 42) CHECK(d.fret == 0); // F#2: only the low E string under the capo
    CHECK((strings & (1u << d.string)) == 0u);
    strings |= 1u << d.string;
  }
  n.string = 3; // a tabbed note still counts as before
  n.fret = 5;
  n.pitch = -1;
  n.onset = 3.0;
  REQUIRE(live.add(n, 7, sink));
  live.commit(sink);
  CHECK(final.back().id == 7);
  CHECK(final.back().string == 3);
  CHECK(final.back().fret == 5);
  n.string = 0; // a pitch-only dead note is no goal
  n.pitch = 60;
  n.techniques = Technique::dead_note;
  CHECK_FALSE(live.add(n, 8, sink));
}

TEST_CASE("the live picking hand plucks the notes fed as the whole-piece one, F1 >= 0.97 where "
          "that does; no allocation between") {
  // As `frethand live` runs both hands: every note of the material arrives live_lead() frames
  // before its onset, with its tab or with its pitch only (a MIDI file, pitch lines), and goes
  // to the synthesizer and the picking hand (LivePicking::schedule); the picking hand is set up
  // at the first frame and steps with the synthesizer. The pluck metric measures its frames
  // against the notes fed, a pitch-only note on the string the live planner gave it (a
  // LiveFingering beside the synthesizer's, which decides as it does). A frame that brings no
  // new tabbed note allocates nothing.
  const Model model = shipped_model("baseline.fhm");
  const Fretboard board;
  const HandSkeleton hand = HandSkeleton::from_hand_length();
  SynthesizerOptions so;
  so.ik = false; // the fretting hand is not measured here
  // A test take of each kind (scales, strums, legato, chords, arpeggios, finger pairs...) up to
  // 45 s.
  std::vector<std::pair<std::string, Score>> material;
  std::vector<std::string> kinds;
  for (repertoire::TakeSpec& take : test_takes()) {
    const std::string kind = take.name.substr(0, take.name.find('_'));
    if (take.score.end_time() > 45 || std::count(kinds.begin(), kinds.end(), kind)) continue;
    kinds.push_back(kind);
    material.emplace_back(take.name, take.score);
  }
#ifdef FRETHAND_TEST_HAS_IO
  Score scale = io::read_score(FRETHAND_SOURCE_DIR "/examples/tabs/scales/G_major.musicxml");
  scale.sort_notes();
  material.emplace_back("G major scale", std::move(scale));
#endif
  REQUIRE(material.size() >= 6);
  double worst_f1 = 1, worst_frame = 0;
  for (const auto& [name, tab] : material)
    for (const bool pitched : {false, true})
      for (const PickingMode mode : {PickingMode::pick, PickingMode::fingers}) {
        const Score fed = pitched ? pitches_only(tab) : tab;
        Synthesizer synth(model, board, hand, so);
        LiveFingering live(so.live);
        LivePlan plan(fed.notes.size());
        PickingOptions po;
        po.mode = mode;
        LivePicking picker(board, hand, po, fed.tempo_map);
        const std::size_t frames = frame_count(fed.end_time() + po.tail, so.fps);
        std::vector<RightHandFrame> seen(frames);
        Pose right{};
        std::size_t next = 0, refused = 0;
        long quiet_allocations = 0;
        std::size_t most_held = 0;
        for (std::size_t k = 0; k < frames; ++k) {
          bool arrived = false;
          for (; next < fed.notes.size() &&
                 first_frame_at(fed.notes[next].onset, so.fps) < k + synth.live_lead();
               ++next) {
            refused += !picker.schedule(synth, fed.notes[next]);
            live.add(fed.notes[next], static_cast<int>(next), plan);
            arrived = true;
          }
          live.commit_before_frame(k + synth.lookahead_frames(), so.fps, plan);
          if (k == 0) {
            synth.start(initial_pose(tab, board, hand));
            picker.start();
          }
          const long before = counting_new::allocations.load();
          picker.step(synth);
          const double t0 = cpu_seconds();
          picker.frame(k, right, &seen[k]);
          worst_frame = std::max(worst_frame, cpu_seconds() - t0);
          most_held = std::max(most_held, picker.held());
          // A tabbed note plans in at its arrival; a pitch-only one at the step that makes its
          // place final, so the tabbed runs' other frames count.
          if (!pitched && !arrived && k > 0)
            quiet_allocations += counting_new::allocations.load() - before;
        }
        CHECK(refused == 0);
        CHECK(picker.dropped() == 0);
        CHECK(quiet_allocations == 0);
        Score placed = tab;
        if (pitched)
          for (std::size_t i = 0; i < placed.notes.size(); ++i)
            placed.notes[i].string = plan.string[i], placed.notes[i].fret = plan.fret[i];
        placed.notes.erase(std::remove_if(placed.notes.begin(), placed.notes.end(),
                                          [](const Note& n) { return n.string < 1; }),
                           placed.notes.end());
        const PluckResult r = evaluate_plucks(seen, so.fps, placed, board, hand);
        // The picking hand planned over the whole piece on the same notes: the live one must
        // pluck as well (a strum the live planner spreads over strings out of order defeats both).
        const PickingPerformance whole = perform_picking(placed, board, hand, po);
        const double whole_f1 = evaluate_plucks(whole.frames, so.fps, placed, board, hand).f1;
        CAPTURE(name);
        CAPTURE(pitched);
        const std::string mode_name = picking_mode_name(mode);
        CAPTURE(mode_name);
        // The window forgets: it holds at most two (fingers: three) times the notes of any 8 s
        // (4 s back, the lead ahead, and the notes kept until a cut leaves every stroke to come as
        // it was).
        std::size_t densest = 0;
        for (std::size_t i = 0, j = 0; i < fed.notes.size(); ++i) {
          while (fed.notes[j].onset < fed.notes[i].onset - 8.0) ++j;
          densest = std::max(densest, i - j + 1);
        }
        MESSAGE(name << std::string(pitched ? ", pitches only" : ", tabbed") << ", "
                     << std::string(picking_mode_name(picker.mode())) << ": pluck F1 " << r.f1
                     << " (P " << r.precision << ", R " << r.recall << ", " << r.targets
                     << " plucks; whole piece " << whole_f1 << "), timing p90 " << r.timing_p90_ms
                     << " ms; " << most_held << " of " << fed.notes.size()
                     << " notes held at most (" << densest << " in 8 s)");
        CHECK(picker.mode() == mode);
        CHECK(r.targets > 0);
        CHECK(r.f1 >= std::min(0.97, whole_f1));
        CHECK(r.f1 >= 0.96);
        // A finger that has not plucked for a while hovers where its last stroke left it, so in
        // fingers mode that stroke's note stays until the finger plays again.
        CHECK(most_held <= (mode == PickingMode::pick ? 2 : 3) * densest);
        worst_f1 = std::min(worst_f1, r.f1);
      }
  MESSAGE("worst live pluck F1 " << worst_f1 << "; worst picking frame (a replan included) "
                                 << worst_frame * 1e3 << " ms");
}
