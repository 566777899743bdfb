// The streaming runtime with the shipped models: long-run stability, IK refinement, limits,
// penetration.
#include <frethand/data/repertoire.hpp>
#include <frethand/perform/initial_pose.hpp>
#include <frethand/perform/synthesizer.hpp>

#include "counting_new.hpp"
#include "shipped_models.hpp"
#include "table2.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

using namespace frethand;

namespace {

using test::shipped_model;

// Exactly ten minutes of mixed test-split material (scales, spider exercises, random notes,
// chords), so that the first and the last ten minutes of the hour play the same notes and a
// difference between them can only be drift.
constexpr double kLoopSeconds = 600.0;

Score ten_minute_tab() {
  repertoire::RepertoireOptions opt;
  opt.seed = 77;
  Score out;
  double t = 0;
  while (t < kLoopSeconds - 1.0) {
    for (const repertoire::TakeSpec& take : repertoire::build_repertoire(opt)) {
      if (take.split != repertoire::Split::test) continue;
      for (Note n : take.score.notes) {
        n.onset += t;
        if (n.onset + n.duration < kLoopSeconds - 1.0) out.notes.push_back(n);
      }
      t += take.score.end_time() + 1.0;
    }
    ++opt.seed;
  }
  out.sort_notes();
  return out;
}

// The score of the first test-split take of the repertoire at `seed` that `wanted` accepts (empty
// if none).
template <class Wanted> Score first_test_take(std::uint64_t seed, Wanted wanted) {
  repertoire::RepertoireOptions ro;
  ro.seed = seed;
  for (const repertoire::TakeSpec& take : repertoire::build_repertoire(ro))
    if (take.split == repertoire::Split::test && wanted(take)) return take.score;
  return {};
}

} // namespace

TEST_CASE("one hour of continuous synthesis: no NaN, no limit violation, F1 >= 0.98, no drift") {
  const Model model = shipped_model("baseline.fhm");
  const Fretboard board;
  const HandSkeleton hand = HandSkeleton::from_hand_length();
  const Score tab = ten_minute_tab();
  const double loop = kLoopSeconds;
  constexpr std::size_t frames = 216000; // 60 min at 60 fps
  REQUIRE(tab.notes.size() > 1000);

  SynthesizerOptions opt;
  opt.note_capacity = 1 << 15;
  Synthesizer synth(model, board, hand, opt);
  synth.start(initial_pose(tab, board, hand));
  // The tab looped: schedule each repetition a loop ahead, as a live input would arrive.
  double scheduled_until = 0;
  NoteAccuracy first, last;
  int violations = 0, non_finite = 0;
  double deepest = 0; // the deepest any finger segment went into the neck, m
  // The synthesizer clamps every frame to synth.limits(): those must lie within Table 2
  // (table2.hpp), and the frames are counted against the Table 2 numbers, not against them.
  const JointLimits limits = synth.limits();
  for (int i = 0; i < kPoseSize; ++i) {
    INFO("pose value " << i);
    CHECK(limits.lower[i] >= table2::range(i).lower - 1e-9);
    CHECK(limits.upper[i] <= table2::range(i).upper + 1e-9);
    CHECK(limits.lower[i] < limits.upper[i]);
  }
  for (std::size_t k = 0; k < frames; ++k) {
    const double t = static_cast<double>(k) / opt.fps;
    while (scheduled_until < t + loop) {
      for (Note n : tab.notes) {
        n.onset += scheduled_until;
        REQUIRE(synth.schedule(n));
      }
      scheduled_until += loop;
    }
    const SynthFrame& f = synth.step();
    for (double v : f.pose) non_finite += !std::isfinite(v);
    violations += table2::violations(f.pose);
    // The goal set of this frame, from the looped tab.
    const double local = std::fmod(t, loop);
    const FretSet goals = goals_at(tab, local);
    const HandFrames posed = forward_kinematics(hand, f.pose);
    const FretSet contacts = detect_contacts(posed, board, hand);
    deepest = std::max(deepest, finger_penetration(posed, board, hand));
    if (k < 36000) first.add(goals, contacts);
    if (k >= frames - 36000) last.add(goals, contacts);
  }
  MESSAGE("hour run: first 10 min F1 " << first.f1() << ", last 10 min F1 " << last.f1() << ", "
                                       << violations << " violations, " << non_finite
                                       << " non-finite values, max penetration " << deepest * 1e3
                                       << " mm (tab loop " << loop << " s)");
  CHECK(non_finite == 0);
  CHECK(deepest <= 0.001); // no finger segment more than 1 mm into the board
  CHECK(violations == 0);
  // Measured 0.9950 and 0.9950 (README). The floor 0.98 is 0.015 below both, more than twice the
  // spread of the Table 4 scales with IK (0.988-0.993): failing it means the synthesis got worse.
  CHECK(first.f1() >= 0.98);
  CHECK(last.f1() >= 0.98);
  CHECK(std::abs(first.f1() - last.f1()) <= 0.02);
}

TEST_CASE("the synthesizer feeds the network the goal features the models were trained on") {
  // Training reads the goal features of `frethand play` CSVs (GoalTrack over the planner's
  // fingering); streaming must build the same ones from scheduled notes, frame by frame.
  repertoire::RepertoireOptions opt;
  opt.seed = 5;
  const Fretboard board;
  const HandSkeleton hand = HandSkeleton::from_hand_length();
  for (const char* name : {"baseline.fhm", "notes_only.fhm"}) {
    const Model model = shipped_model(name);
    const Architecture& a = model.architecture();
    int takes = 0;
    for (const repertoire::TakeSpec& take : repertoire::build_repertoire(opt)) {
      if (take.split != repertoire::Split::test || ++takes > 6) continue;
      const Fingering plan = plan_fingering(take.score);
      const GoalTrack track(take.score, 60.0, 0.0, &plan);
      SynthesizerOptions so;
      so.ik = false;
      Synthesizer synth(model, board, hand, so);
      REQUIRE(synth.schedule(take.score) == 0);
      synth.start(initial_pose(take.score, board, hand));
      const auto frames = static_cast<std::size_t>(take.score.end_time() * 60.0) + 90;
      std::vector<float> expected(static_cast<std::size_t>(a.goal_features));
      double worst = 0;
      for (std::size_t k = 0; k < frames; ++k) {
        synth.step();
        for (int j = 0; j < a.n_goal_frames; ++j) {
          // The latest pass is for the frame network_lead() ahead of the one shown.
          track.frame_features(k + static_cast<std::size_t>(synth.network_lead() + j), board,
                               expected.data(), a.goal_encoding);
          for (int i = 0; i < a.goal_features; ++i)
            worst = std::max(
                worst,
                static_cast<double>(std::abs(
                    expected[static_cast<std::size_t>(i)] -
                    synth.goal_inputs()[static_cast<std::size_t>(j * a.goal_features + i)])));
        }
      }
      INFO(std::string(name) << " " << take.name);
      CHECK(worst < 1e-6);
    }
  }
}

TEST_CASE("notes at times far past any take are scheduled without overflowing frame indices") {
  const Model model = shipped_model("notes_only.fhm");
  Synthesizer synth(model, Fretboard{}, HandSkeleton::from_hand_length());
  Note far;
  far.string = 2;
  far.fret = 5;
  far.onset = 1e300;
  far.duration = 1e300;
  REQUIRE(synth.schedule(far));
  synth.start(rest_pose());
  for (int k = 0; k < 3; ++k) CHECK(std::isfinite(synth.step().pose[0]));
  CHECK(std::all_of(synth.goal_inputs().begin(), synth.goal_inputs().end(),
                    [](float v) { return v == 0.0f || std::isfinite(v); }));
}

TEST_CASE("a model without pose history shows a centred average of its wrist, without lag") {
  // Notes Only's output depends on the goal window alone, so a synthesizer without smoothing
  // gives the network's output of every frame; the smoothed one must show, at frame k, those
  // outputs' Gaussian average over k - lead .. k + lead (frame 0's before the start) on the
  // wrist and frame k's own fingers, and allocate nothing while stepping.
  const Model model = shipped_model("notes_only.fhm");
  const Fretboard board;
  const HandSkeleton hand = HandSkeleton::from_hand_length();
  const Score score = first_test_take(
      11, [](const repertoire::TakeSpec& take) { return take.score.notes.size() > 20; });
  REQUIRE(score.notes.size() > 20);
  const auto frames = static_cast<std::size_t>(score.end_time() * 60.0) + 30;
  SynthesizerOptions raw_options, smooth_options;
  raw_options.ik = smooth_options.ik = false;
  raw_options.wrist_smoothing = 0.0;
  smooth_options.wrist_smoothing = 2.5;
  Synthesizer raw(model, board, hand, raw_options), smooth(model, board, hand, smooth_options);
  CHECK(raw.network_lead() == 0);
  const int lead = smooth.network_lead();
  CHECK(lead == 8); // ceil(3 sigma)
  const Pose initial = initial_pose(score, board, hand);
  std::vector<Pose> out;
  for (Synthesizer* s : {&raw, &smooth}) {
    REQUIRE(s->schedule(score) == 0);
    s->start(initial);
  }
  for (std::size_t k = 0; k < frames + static_cast<std::size_t>(lead); ++k)
    out.push_back(raw.step().network_pose);
  double worst_wrist = 0, worst_fingers = 0, moved = 0;
  const long before = counting_new::allocations.load();
  double worst_shown = 0; // without IK the pose shown is the network's, wrist average included
  for (std::size_t k = 0; k < frames; ++k) {
    const SynthFrame& frame = smooth.step();
    const Pose& shown = frame.network_pose;
    for (int i = 0; i < kPoseSize; ++i)
      worst_shown = std::max(worst_shown, std::abs(frame.pose[i] - shown[i]));
    std::array<double, kWristDofs> sum{};
    double total = 0;
    for (int d = -lead; d <= lead; ++d) {
      const double w = std::exp(-0.5 * d * d / (2.5 * 2.5));
      const Pose& q = out[static_cast<std::size_t>(std::max<long>(0, static_cast<long>(k) + d))];
      for (int i = 0; i < kWristDofs; ++i) sum[static_cast<std::size_t>(i)] += w * q[i];
      total += w;
    }
    for (int i = 0; i < kWristDofs; ++i) {
      worst_wrist =
          std::max(worst_wrist, std::abs(shown[i] - sum[static_cast<std::size_t>(i)] / total));
      moved = std::max(moved, std::abs(shown[i] - out[k][i]));
    }
    for (int i = kWristDofs; i < kPoseSize; ++i)
      worst_fingers = std::max(worst_fingers, std::abs(shown[i] - out[k][i]));
  }
  CHECK(counting_new::allocations.load() == before);
  MESSAGE("largest wrist change by the average " << moved << ", error against the reference "
                                                 << worst_wrist);
  CHECK(worst_wrist < 1e-9);
  CHECK(worst_shown == 0.0);
  CHECK(worst_fingers == 0.0);
  CHECK(moved > 1e-4); // the average does change the wrist
}

TEST_CASE("with IK, the shown wrist is the centred average of the refined wrists; fingers stay on "
          "their goals and hover low") {
  // Network and refinement run network_lead() frames ahead, and the refined poses feed the
  // history whether the wrist shown is averaged or not, so a synthesizer without the average
  // gives the refined pose of every frame. With it, frame k's wrist rotation must be those poses'
  // Gaussian average over k - lead .. k + lead (its position too, but for where the neck is
  // cleared once more), the notes must be played as well, and the wrist jerk must fall.
  const Fretboard board;
  const HandSkeleton hand = HandSkeleton::from_hand_length();
  const Score score =
      first_test_take(13, [](const repertoire::TakeSpec& take) { return take.kind == "chords"; });
  REQUIRE(score.notes.size() > 20);
  const auto frames = static_cast<std::size_t>(score.end_time() * 60.0) + 30;
  for (const std::string file : {"baseline.fhm", "notes_only.fhm"}) {
    INFO(file);
    const Model model = shipped_model(file);
    SynthesizerOptions raw_options, smooth_options;
    raw_options.wrist_smoothing = 0.0;
    raw_options.max_hover = std::numeric_limits<double>::infinity();
    Synthesizer raw(model, board, hand, raw_options), smooth(model, board, hand, smooth_options);
    CHECK(raw.network_lead() == 0);
    const int lead = smooth.network_lead();
    CHECK(lead == 9); // ceil(3 sigma), sigma = 3 frames
    const Pose initial = initial_pose(score, board, hand);
    for (Synthesizer* s : {&raw, &smooth}) {
      REQUIRE(s->schedule(score) == 0);
      s->start(initial);
    }
    std::vector<Pose> refined, shown;
    shown.reserve(frames);
    for (std::size_t k = 0; k < frames + static_cast<std::size_t>(lead); ++k)
      refined.push_back(raw.step().pose);
    const long before = counting_new::allocations.load();
    for (std::size_t k = 0; k < frames; ++k) shown.push_back(smooth.step().pose);
    CHECK(counting_new::allocations.load() == before);
    double worst_rotation = 0, worst_position = 0;
    for (std::size_t k = 0; k < frames; ++k) {
      std::array<double, kWristDofs> sum{};
      double total = 0;
      for (int d = -lead; d <= lead; ++d) {
        const double w = std::exp(-0.5 * d * d / 9.0);
        const Pose& q =
            refined[static_cast<std::size_t>(std::max<long>(0, static_cast<long>(k) + d))];
        for (int i = 0; i < kWristDofs; ++i) sum[static_cast<std::size_t>(i)] += w * q[i];
        total += w;
      }
      for (int i = 0; i < kWristDofs; ++i) {
        const double error = std::abs(shown[k][i] - sum[static_cast<std::size_t>(i)] / total);
        double& worst = i < pose_index::wrist_position + 3 ? worst_position : worst_rotation;
        worst = std::max(worst, error);
      }
    }
    refined.resize(frames);
    // Lifted fingertips over the strings: at most max_hover above the contact band when shown
    // (within the IK's tolerance, but where the finger cannot reach that low), higher as the
    // refinement leaves them.
    const double ceiling = board.string_height + smooth_options.refine.contact.contact_threshold +
                           smooth_options.max_hover + hand.pad_radius;
    const auto share_above_ceiling = [&](const std::vector<Pose>& poses) {
      std::size_t over = 0, above = 0;
      for (const Pose& q : poses)
        for (int f = 1; f <= kFingerCount; ++f) {
          const Vec3 tip = fingertip_position(hand, q, f);
          const FretCell cell = board.nearest_cell(tip);
          if (cell.string == 0 || cell.fret == 0) continue;
          ++over;
          above += tip.y > ceiling + 5e-4;
        }
      return over ? double(above) / double(over) : 0.0;
    };
    const double shown_above = share_above_ceiling(shown),
                 refined_above = share_above_ceiling(refined);
    MESSAGE(file << ": fingertips over the strings higher than max_hover: " << refined_above
                 << " refined, " << shown_above << " shown");
    CHECK(shown_above < 0.05);
    CHECK(refined_above > 0.2);
    const JointLimits limits = table2_limits();
    const EvaluationResult plain = evaluate_poses(refined, 60.0, score, board, hand, limits);
    const EvaluationResult smoothed = evaluate_poses(shown, 60.0, score, board, hand, limits);
    MESSAGE(file << ": F1 " << plain.accuracy.f1() << " -> " << smoothed.accuracy.f1()
                 << ", wrist jerk " << plain.wrist_jerk << " -> " << smoothed.wrist_jerk
                 << " m/s^3, penetration " << plain.max_penetration * 1e3 << " -> "
                 << smoothed.max_penetration * 1e3 << " mm, wrist position off the average "
                 << worst_position * 1e3 << " mm");
    CHECK(worst_rotation < 1e-9);
    CHECK(worst_position < 0.01);
    CHECK(smoothed.accuracy.f1() > plain.accuracy.f1() - 0.01);
    CHECK(smoothed.wrist_jerk < plain.wrist_jerk / 5);
    CHECK(smoothed.max_penetration < 0.001);
    CHECK(smoothed.joint_limit_violations == 0);
  }
}
