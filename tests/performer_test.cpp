// Fingering planner, goal track, note-accuracy metric and the procedural performer.
#include <frethand/data/repertoire.hpp>
#include <frethand/eval/metrics.hpp>
#include <frethand/eval/realism.hpp>
#include <frethand/io/reader.hpp>
#include <frethand/perform/procedural.hpp>
#include <frethand/plan/fingering.hpp>

#include "corpus.hpp"
#include "tab_note.hpp"
#include "table2.hpp"

#include <doctest/doctest.h>

#include <string>

using namespace frethand;

namespace {

using test::tab_note;

// Table 4 protocol: a major scale, eighth notes, fretted notes only, up and down.
Score table4_scale(int key, double bpm, int octaves) {
  const int position = repertoire::first_scale_position(key, octaves);
  REQUIRE(position > 0);
  std::vector<repertoire::Event> events;
  repertoire::append_single_notes(
      events, repertoire::up_and_down(repertoire::major_scale_in_position(key, position, octaves)),
      0.5);
  return repertoire::make_score(events, bpm);
}

// Per note of s, the share of its frames (onset <= t < onset + duration) in which the procedural
// performer's fingertips press its (string, fret).
std::vector<double> pressed_share(const Score& s) {
  const Fretboard board;
  const HandSkeleton hand = HandSkeleton::from_hand_length();
  const Performance perf = perform_procedural(s, board, hand);
  std::vector<double> share;
  for (const Note& n : s.notes) {
    int frames = 0, pressed = 0;
    for (std::size_t k = 0; k < perf.poses.size(); ++k) {
      const double t = static_cast<double>(k) / perf.fps;
      if (t < n.onset || t >= n.onset + n.duration) continue;
      ++frames;
      pressed += detect_contacts(forward_kinematics(hand, perf.poses[k]), board, hand)
                     .fret[n.string - 1] == n.fret;
    }
    share.push_back(frames ? static_cast<double>(pressed) / frames : 0.0);
  }
  return share;
}

} // namespace

TEST_CASE("frame scores: TP/FP/FN, frame-averaged and micro P/R/F1") {
  FretSet goals, contacts;
  goals.add(3, 5);
  goals.add(2, 6);
  contacts.add(3, 5);
  contacts.add(1, 2);
  const FrameCounts c = score_frame(goals, contacts);
  CHECK(c.tp == 1);
  CHECK(c.fp == 1);
  CHECK(c.fn == 1);
  NoteAccuracy acc;
  acc.add(goals, contacts);      // P 0.5 R 0.5
  acc.add(FretSet{}, FretSet{}); // not scored
  acc.add(goals, FretSet{});     // P 0 (zero denominator) R 0
  CHECK(acc.scored_frames() == 2);
  CHECK(acc.precision() == doctest::Approx(0.25));
  CHECK(acc.recall() == doctest::Approx(0.25));
  CHECK(acc.f1() == doctest::Approx(0.25));
  CHECK(acc.micro_precision() == doctest::Approx(0.5));
  CHECK(acc.micro_recall() == doctest::Approx(1.0 / 4.0));
  // The highest fret per string is the one that counts.
  FretSet two;
  two.add(4, 3);
  two.add(4, 7);
  two.add(4, 5);
  CHECK(two.fret[3] == 7);
  CHECK(two.count() == 1);
}

TEST_CASE("goal track: onset <= t < onset + duration, open and dead notes are no goals") {
  Score s;
  s.notes = {tab_note(2, 3, 0.0, 0.5), tab_note(3, 0, 0.0, 0.5), tab_note(1, 5, 0.5, 0.25)};
  Note dead = tab_note(4, 4, 0.5, 0.25);
  dead.techniques = Technique::dead_note;
  s.notes.push_back(dead);
  const GoalTrack track(s, 60);
  CHECK(track.at(0).fret[1] == 3);
  CHECK(track.at(0).count() == 1);
  CHECK(track.at(29).fret[1] == 3);
  CHECK(track.at(30).fret[1] == 0); // t = 0.5 is the end of the first note
  CHECK(track.at(30).fret[0] == 5);
  CHECK(track.at(30).count() == 1); // the dead note is not a goal
  CHECK(track.at(45).empty());
  float features[kGoalFeaturesPerFrame];
  track.frame_features(0, Fretboard{}, features);
  const Vec3 g = Fretboard{}.goal_point(2, 3);
  CHECK(features[2] == doctest::Approx(g.x));
  CHECK(features[3] == doctest::Approx(g.z));
  CHECK(features[0] == 0.0f);
}

TEST_CASE("one frame rule: the goal track and the performer span frame_count frames") {
  CHECK(frame_count(0.0, 60) == 1);
  CHECK(frame_count(0.75, 60) == 46);         // frame 45 shows 0.75 s itself
  CHECK(frame_count(0.75 + 1e-12, 60) == 46); // rounding off a frame boundary adds none
  CHECK(frame_count(0.76, 60) == 47);
  CHECK(frames_within(0.76, 60) == 46);
  Score s;
  s.notes = {tab_note(2, 3, 0.0, 0.5), tab_note(1, 5, 0.5, 0.26)};
  ProceduralOptions o;
  CHECK(GoalTrack(s, o.fps, o.tail).frame_count() == frame_count(s.end_time() + o.tail, o.fps));
  CHECK(perform_procedural(s, Fretboard{}, HandSkeleton::from_hand_length(), o).poses.size() ==
        frame_count(s.end_time() + o.tail, o.fps));
}

TEST_CASE("contact: a pad on its goal is in contact, 2 mm above the string is the limit") {
  const Fretboard board;
  const HandSkeleton hand = HandSkeleton::from_hand_length();
  const JointLimits limits = table2_limits();
  Pose p = rest_pose();
  const Vec3 goal = pad_contact_point(board, hand, 3, 5);
  p[pose_index::wrist_position + 2] = goal.z + hand.mcp_offset[0].z;
  // The index pad placed by IK; how far from its target, by FK of the pose (not the solver's
  // flag), and well within the 0.1 mm either side of the contact limit tried below.
  const auto place = [&](const Vec3& target) {
    solve_finger_ik(hand, limits, p, 1, target);
    return glm::length(fingertip_position(hand, p, 1) - target);
  };
  REQUIRE(place(goal) <= 1e-5);
  FretSet c = detect_contacts(forward_kinematics(hand, p), board, hand);
  CHECK(c.fret[2] == 5);
  const double limit = board.string_height + 0.002 + hand.pad_radius;
  REQUIRE(place(Vec3(goal.x, limit - 1e-4, goal.z)) <= 1e-5);
  CHECK(detect_contacts(forward_kinematics(hand, p), board, hand).fret[2] == 5);
  REQUIRE(place(Vec3(goal.x, limit + 1e-4, goal.z)) <= 1e-5);
  CHECK(detect_contacts(forward_kinematics(hand, p), board, hand).fret[2] == 0);
}

TEST_CASE("fingering: one finger per fret in a scale position, annotations kept") {
  Score s = table4_scale(repertoire::key_from_name("G"), 120, 2);
  const Fingering f = plan_fingering(s);
  REQUIRE(f.events.size() == s.notes.size());
  for (const FingeredEvent& e : f.events) {
    CHECK(e.finger[0] >= 1);
    CHECK(e.finger[0] <= 4);
    // within a position a note's finger is its fret offset from the index, +-1 for stretches
    CHECK(std::abs(e.notes[0].fret - (e.position + e.finger[0] - 1)) <= 1);
  }
  s.notes[3].finger = 4; // annotate a finger the planner would not choose
  const Fingering g = plan_fingering(s);
  CHECK(g.finger_of_note[3] == 4);
  // The streaming planner with a look-ahead comes within 5 % of the whole-piece optimum.
  const Score plain = table4_scale(repertoire::key_from_name("G"), 120, 2);
  const double optimum = plan_fingering(plain).total_cost;
  const double streamed = plan_fingering_streaming(plain, 8).total_cost;
  MESSAGE("fingering cost: whole piece " << optimum << ", streaming (8 events ahead) " << streamed);
  CHECK(streamed >= optimum - 1e-9);
  CHECK(streamed <= 1.05 * optimum + 1e-9);
}

TEST_CASE("fingering: chords get distinct ordered fingers or an index barre") {
  Score s;
  // Open C major (frets 1,2,3 on strings 2,4,5) and an F barre chord at fret 1.
  s.notes = {tab_note(2, 1, 0, 1), tab_note(4, 2, 0, 1), tab_note(5, 3, 0, 1)};
  for (auto [string, fret] : {std::pair{1, 1}, {2, 1}, {3, 2}, {4, 3}, {5, 3}, {6, 1}})
    s.notes.push_back(tab_note(string, fret, 1.0, 1));
  s.sort_notes();
  const Fingering f = plan_fingering(s);
  REQUIRE(f.events.size() == 2);
  CHECK(f.events[0].finger == std::vector<int>{1, 2, 3});
  int index_uses = 0;
  for (int finger : f.events[1].finger) index_uses += finger == 1;
  CHECK(index_uses == 3); // strings 1, 2 and 6 at fret 1: an index barre
  CHECK(f.unplayable.empty());
}

TEST_CASE("Table 4 protocol: major scales E G B Eb Gb Bb at 80/100/120 BPM, F1 >= 0.95") {
  const Fretboard board;
  const HandSkeleton hand = HandSkeleton::from_hand_length();
  const JointLimits limits = table2_limits();
  for (const char* key : {"E", "G", "B", "Eb", "Gb", "Bb"}) {
    for (double bpm : {80.0, 100.0, 120.0}) {
      const Score s = table4_scale(repertoire::key_from_name(key), bpm, 2);
      const Performance perf = perform_procedural(s, board, hand);
      const EvaluationResult r = evaluate_poses(perf.poses, perf.fps, s, board, hand, limits);
      // The performer clamps to table2_limits(): count against the Table 2 numbers instead.
      int violations = 0;
      for (const Pose& p : perf.poses) violations += table2::violations(p);
      MESSAGE(std::string(key) << " major " << bpm << " BPM: P " << r.accuracy.precision() << " R "
                               << r.accuracy.recall() << " F1 " << r.accuracy.f1()
                               << ", violations " << violations << ", penetration "
                               << r.max_penetration * 1000 << " mm");
      CHECK(r.accuracy.f1() >= 0.95);
      CHECK(violations == 0);
      CHECK(r.max_penetration <= 0.001);
    }
  }
}

// The wrist and the pad centres of index..little of every frame, as measure_realism takes them.
RealismResult realism_of(const Performance& perf, const HandSkeleton& hand) {
  std::vector<Vec3> wrist;
  std::vector<std::array<Vec3, kFingerCount>> tips;
  for (const Pose& p : perf.poses) {
    const HandFrames fk = forward_kinematics(hand, p);
    wrist.push_back(wrist_position(p));
    std::array<Vec3, kFingerCount> t{};
    for (int f = 1; f <= kFingerCount; ++f)
      t[static_cast<std::size_t>(f - 1)] = fk.position[fingertip_joint(f)];
    tips.push_back(t);
  }
  return measure_realism(wrist, tips, perf.fps);
}

TEST_CASE("the procedural teacher moves like a guitarist: hover, shifts, smoothness, accuracy") {
  // Pooled over the repertoire's test takes (every kind, shifts across the neck included):
  // fingers just clear of the strings, human position shifts, a smooth wrist, and the notes
  // still played. The real guitarist: hover 3.0 / 7.9 mm, shifts 0.27 s at 0.44 m/s, filtered
  // wrist jerk 28 m/s^3.
  const Fretboard board;
  const HandSkeleton hand = HandSkeleton::from_hand_length();
  double frames = 0, f1 = 0, hover_median = 0, hover_p90 = 0, jerk = 0;
  std::vector<double> shift_durations, shift_peaks;
  int violations = 0;
  double penetration = 0;
  for (const repertoire::TakeSpec& spec : repertoire::build_repertoire({0.3, 3})) {
    if (spec.split != repertoire::Split::test) continue;
    // Not the chords moved as shapes: most are barres, which press more strings than their one
    // fingertip contact counts (performer_data_test checks their best takes).
    if (spec.name.rfind("chords_moving", 0) == 0) continue;
    const Performance perf = perform_procedural(spec.score, board, hand);
    const EvaluationResult e =
        evaluate_poses(perf.poses, perf.fps, spec.score, board, hand, table2_limits());
    const RealismResult r = realism_of(perf, hand);
    const double n = static_cast<double>(perf.poses.size());
    frames += n;
    f1 += n * e.accuracy.f1();
    hover_median += n * r.hover_median_mm;
    hover_p90 += n * r.hover_p90_mm;
    jerk += n * r.wrist_jerk_filtered;
    for (const realism::Shift& sh : r.shift_list) {
      shift_durations.push_back(sh.duration_s);
      shift_peaks.push_back(sh.peak_speed_mm_s / 1000.0);
    }
    for (const Pose& p : perf.poses) violations += table2::violations(p);
    penetration = std::max(penetration, e.max_penetration);
  }
  REQUIRE(frames > 0);
  REQUIRE(shift_durations.size() >= 5);
  const double shift_median = realism::median(shift_durations);
  const double peak_median = realism::median(shift_peaks);
  MESSAGE("test takes: F1 " << f1 / frames << ", hover " << hover_median / frames << " / "
                            << hover_p90 / frames << " mm, " << shift_durations.size()
                            << " shifts, median " << shift_median << " s at " << peak_median
                            << " m/s, filtered wrist jerk " << jerk / frames << " m/s^3");
  CHECK(f1 / frames >= 0.95);
  CHECK(hover_median / frames <= 5.0);
  CHECK(hover_p90 / frames <= 10.0);
  CHECK(shift_median >= 0.18);
  CHECK(peak_median <= 0.6);
  CHECK(jerk / frames <= 35.0);
  CHECK(violations == 0);
  CHECK(penetration <= 0.001);
}

TEST_CASE("the procedural teacher holds a two-note shape before a long jump") {
  // Half notes at 60 BPM (2 s): a two-note shape at fret 3, then the same shape 10 frets up. The
  // hand jumps fast at the end of the held notes instead of leaving them early for a slow shift.
  Score s;
  for (int k = 0; k < 4; ++k) {
    const int fret = k % 2 ? 13 : 3;
    s.notes.push_back(tab_note(5, fret + 2, 2.0 * k, 2.0));
    s.notes.push_back(tab_note(6, fret, 2.0 * k, 2.0));
  }
  s.sort_notes();
  const std::vector<double> share = pressed_share(s);
  for (std::size_t i = 0; i < share.size(); ++i)
    CHECK_MESSAGE(share[i] >= 0.8, "note " << i << " pressed for " << share[i]);
}

TEST_CASE("the procedural teacher keeps a chord's tones pressed under an arpeggio") {
  // An open C major shape picked one string at a time, each note ringing to the end of the bar,
  // and an A major shape (three notes at fret 2) the same way: every fretted tone stays pressed
  // while the later ones are picked.
  Score s;
  const std::vector<std::pair<int, int>> c_major{{5, 3}, {4, 2}, {2, 1}};
  const std::vector<std::pair<int, int>> a_major{{4, 2}, {3, 2}, {2, 2}};
  for (int bar = 0; bar < 4; ++bar) {
    const auto& shape = bar % 2 ? a_major : c_major;
    for (std::size_t i = 0; i < shape.size(); ++i) {
      const double onset = 2.0 * bar + 0.5 * static_cast<double>(i);
      s.notes.push_back(tab_note(shape[i].first, shape[i].second, onset, 2.0 * (bar + 1) - onset));
    }
  }
  s.sort_notes();
  const std::vector<double> share = pressed_share(s);
  for (std::size_t i = 0; i < share.size(); ++i)
    CHECK_MESSAGE(share[i] >= 0.8, "note " << i << " (string " << s.notes[i].string << ", fret "
                                           << s.notes[i].fret << ") pressed for " << share[i]);
}

TEST_CASE("the procedural teacher: one seed, one take; another seed, another take") {
  const Fretboard board;
  const HandSkeleton hand = HandSkeleton::from_hand_length();
  const Score s = table4_scale(repertoire::key_from_name("G"), 100, 2);
  ProceduralOptions a, b;
  a.seed = b.seed = 7;
  const Performance first = perform_procedural(s, board, hand, a);
  const Performance again = perform_procedural(s, board, hand, b);
  b.seed = 8;
  const Performance other = perform_procedural(s, board, hand, b);
  REQUIRE(first.poses.size() == other.poses.size());
  CHECK(first.poses == again.poses);
  double largest = 0; // the wrist differs between seeds by its drift, a millimetre or so
  for (std::size_t k = 0; k < first.poses.size(); ++k)
    largest = std::max(
        largest, glm::length(wrist_position(first.poses[k]) - wrist_position(other.poses[k])));
  CHECK(largest > 2e-4);
  CHECK(largest < 5e-3);
  // The wrist is never frozen: it moves in nearly every frame, slowly.
  const RealismResult r = realism_of(first, hand);
  std::size_t still = 0;
  for (std::size_t k = 1; k < first.poses.size(); ++k)
    still +=
        glm::length(wrist_position(first.poses[k]) - wrist_position(first.poses[k - 1])) < 1e-6;
  CHECK(still < first.poses.size() / 20);
  CHECK(r.wrist_jerk_filtered < 35.0);
}

TEST_CASE("fingering agreement with the annotated corpus files" * doctest::test_suite("corpus")) {
  int agree = 0, total = 0;
  for (const char* file :
       {"guitarpro/gpx/Fingering.gpx", "guitarpro/gp5/effects.gp5", "guitarpro/gp/left-hand-tap.gp",
        "guitarpro/gp4/fingering.gp4", "musicxml/32a-Notations.xml"}) {
    Score s = io::read_score(test::corpus_file(file));
    std::vector<std::optional<int>> truth;
    for (Note& n : s.notes) truth.push_back(n.finger), n.finger.reset();
    const Fingering f = plan_fingering(s);
    int file_agree = 0, file_total = 0;
    for (std::size_t i = 0; i < s.notes.size(); ++i) {
      if (!truth[i] || *truth[i] < 1 || !s.notes[i].is_fretting_goal())
        continue; // fretting fingers only
      ++file_total;
      file_agree += f.finger_of_note[i] == *truth[i];
    }
    MESSAGE(std::string(file) << ": planner agrees with " << file_agree << "/" << file_total
                              << " annotated fingers");
    agree += file_agree;
    total += file_total;
  }
  MESSAGE("fingering agreement overall: " << agree << "/" << total << " = "
                                          << double(agree) / total);
  REQUIRE(total > 100);
  CHECK(double(agree) / total >= 0.6);
}
