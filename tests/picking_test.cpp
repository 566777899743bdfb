// The picking hand: the guitar past the neck (guitar_body.hpp), the mirrored right hand
// (picking_hand.hpp), the plucked notes and the pluck metric (eval/pluck.hpp), and the picking
// performer (perform/picking.hpp) on the Table 4 scales, repertoire takes and corpus files.
#include <frethand/core/guitar_body.hpp>
#include <frethand/core/picking_hand.hpp>
#include <frethand/data/repertoire.hpp>
#include <frethand/eval/pluck.hpp>
#include <frethand/io/notes_json.hpp>
#include <frethand/io/reader.hpp>
#include <frethand/perform/picking.hpp>
#include <frethand/plan/played_order.hpp>

#include "corpus.hpp"
#include "counting_new.hpp"
#include "tab_note.hpp"

#include <doctest/doctest.h>

#include <cstdint>
#include <string>
#include <vector>

using namespace frethand;

namespace {

using test::tab_note;

struct Measured {
  PluckResult pluck;
  int violations = 0;
  PickingMode mode = PickingMode::pick;
  // The forearm over all frames, metres: its contact's distance from the forearm rest in plan
  // view and from the bone, the bone's length error, the frames whose elbow lies over the body,
  // how deep the bone goes into the body, and the contact's largest step between two frames per
  // metre the wrist moved (a jump shows as a step while the wrist hardly moves).
  double rest_distance = 0, bone_distance = 0, length_error = 0, body_depth = 0, contact_step = 0;
  int elbows_over_body = 0;
};

// How far `p` lies from the forearm rest's arc in plan view: from the outline along the ray from
// the outline's centre, or (outside the arc's directions) the whole distance to that ray's
// outline point plus 1 mm.
double distance_from_rest(const Fretboard& board, const GuitarBody& body, const Vec3& p) {
  const double dx = p.x, dz = p.z - body.outline_centre * board.scale_length;
  const double r = std::hypot(dx, dz);
  double off = std::abs(r - body.outline_radius(board, dx / r, dz / r));
  const double angle = std::atan2(-dz, dx);
  if (angle > body.forearm_rest_from + 1e-9 || angle < body.forearm_rest_to - 1e-9) off += 0.001;
  return off;
}

// Distance from p to the segment ab.
double distance_to_segment(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double t = std::clamp(glm::dot(p - a, ab) / glm::dot(ab, ab), 0.0, 1.0);
  return glm::length(p - (a + ab * t));
}

Measured measure(const Score& score, PickingMode mode, double fps = 60.0) {
  Fretboard board;
  board.tuning = score.tuning;
  const HandSkeleton hand = HandSkeleton::from_hand_length();
  PickingOptions o;
  o.mode = mode;
  o.fps = fps;
  const PickingPerformance perf = perform_picking(score, board, hand, o);
  Measured m;
  m.mode = perf.mode;
  m.pluck = evaluate_plucks(perf.frames, fps, score, board, hand);
  const JointLimits limits = picking_hand_limits(board);
  for (const Pose& p : perf.poses) m.violations += count_limit_violations(p, limits);
  for (std::size_t k = 0; k < perf.frames.size(); ++k) {
    const RightHandFrame& f = perf.frames[k];
    const Vec3 contact = f.forearm_contact, elbow = f.forearm_elbow, hand_wrist = f.joint[wrist];
    m.rest_distance = std::max(m.rest_distance, distance_from_rest(board, o.body, contact));
    m.bone_distance = std::max(m.bone_distance, distance_to_segment(contact, elbow, hand_wrist));
    m.length_error =
        std::max(m.length_error, std::abs(glm::length(hand_wrist - elbow) - kForearmLength));
    if (o.body.contains(board, elbow.x, elbow.z)) ++m.elbows_over_body;
    for (int i = 0; i <= 100; ++i)
      m.body_depth = std::max(
          m.body_depth, o.body.solid_depth(board, elbow + (hand_wrist - elbow) * (i / 100.0)));
    if (k > 0) {
      const RightHandFrame& before = perf.frames[k - 1];
      const double step = glm::length(contact - before.forearm_contact);
      const double moved = glm::length(hand_wrist - before.joint[wrist]);
      m.contact_step = std::max(m.contact_step, step / (moved + 1e-4));
    }
  }
  return m;
}

void check_targets(const Measured& m, const std::string& what) {
  CAPTURE(what);
  MESSAGE(what << " (" << std::string(picking_mode_name(m.mode)) << "): F1 " << m.pluck.f1 << " P "
               << m.pluck.precision << " R " << m.pluck.recall << " p90 " << m.pluck.timing_p90_ms
               << " ms, " << m.pluck.targets << " plucks, string intrusion "
               << m.pluck.max_string_intrusion * 1000 << " mm, body "
               << m.pluck.max_body_intrusion * 1000 << " mm");
  CHECK(m.pluck.f1 >= 0.97);
  CHECK(m.pluck.timing_p90_ms <= 1000.0 / 60.0);
  CHECK(m.violations == 0);
  CHECK(m.pluck.max_string_intrusion <= 0.001);
  CHECK(m.pluck.max_body_intrusion <= 0.001);
  MESSAGE(what << " forearm: contact off the rest " << m.rest_distance * 1000
               << " mm, off the bone " << m.bone_distance * 1000 << " mm, length error "
               << m.length_error << " m, elbows over the body " << m.elbows_over_body
               << ", in the body " << m.body_depth * 1000 << " mm, contact step per wrist step "
               << m.contact_step);
  CHECK(m.rest_distance <= 0.0005);
  CHECK(m.bone_distance <= 0.0005);
  CHECK(m.length_error <= 1e-6);
  CHECK(m.elbows_over_body == 0);
  CHECK(m.body_depth <= 0.001);
  CHECK(m.contact_step <= 5.0);
}

// One track: a picking hand plays one part.
Score read(const std::string& path) {
  io::ReadOptions options;
  options.track = 0;
  return played_order(io::read_score(path, options));
}

} // namespace

TEST_CASE("the guitar past the neck: strings nut to saddle, body, picking zone") {
  const Fretboard board;
  const GuitarBody body;
  // Strings end at the saddles with the bridge spread, on the neck's taper.
  CHECK(string_axis_point(board, 1, board.scale_length).x ==
        doctest::Approx(-0.5 * board.bridge_string_spread));
  CHECK(string_axis_point(board, 6, 0.0).x == doctest::Approx(0.5 * board.nut_string_spread));
  CHECK(string_axis_point(board, 3, 0.3).y ==
        doctest::Approx(board.string_height - 0.5 * board.string_diameter));
  // The picking zone lies over the body, between the end of the board and the bridge.
  const double z0 = body.picking_zone_start(board), z1 = body.picking_zone_end(board);
  CHECK(z0 == doctest::Approx(board.fret_position(24) + 0.01));
  CHECK(z0 < z1);
  CHECK(body.contains(board, 0.0, z0));
  CHECK(body.contains(board, 0.0, board.scale_length));
  CHECK_FALSE(body.contains(board, 0.0, 0.3));
  CHECK_FALSE(body.contains(board, 0.3, board.scale_length));
  // Solid: under the body's top, the bridge plate, the board's end; the air above is free.
  CHECK(body.solid_depth(board, Vec3(0.1, body.top - 0.005, 0.8)) == doctest::Approx(0.005));
  CHECK(body.solid_depth(board, Vec3(0.0, 0.001, board.scale_length + 0.01)) > 0.0);
  CHECK(body.solid_depth(board, Vec3(0.0, -0.002, z0 - 0.02)) > 0.0);
  CHECK(body.solid_depth(board, Vec3(0.0, 0.004, 0.55)) == 0.0);
  // A capsule of 7 mm radius 5 mm above a string's axis holds 2.35 mm of it.
  const Vec3 above = string_axis_point(board, 2, 0.5) + Vec3(0, 0.005, 0);
  CHECK(string_intrusion(board, 2, above - Vec3(0, 0, 0.01), above + Vec3(0, 0, 0.01), 0.007) ==
        doctest::Approx(0.007 + 0.5 * board.string_diameter - 0.005).epsilon(1e-6));
}

TEST_CASE("the picking hand is the fretting hand mirrored: a right hand") {
  const HandSkeleton hand = HandSkeleton::from_hand_length();
  Pose p = rest_pose();
  const HandFrames left = forward_kinematics(hand, p);
  const HandFrames right = picking_hand_frames(hand, p);
  for (int j = 0; j < kJointCount; ++j)
    CHECK(glm::length(right.position[j] - mirror_to_engine(left.position[j])) < 1e-12);
  // Handedness in the fretboard frame: (index knuckle - little knuckle) x (distal) . palmar has
  // opposite signs for the two hands.
  const auto chirality = [](const HandFrames& f) {
    const Vec3 across = f.position[index_mcp] - f.position[little_mcp];
    const Vec3 distal = f.position[middle_mcp] - f.position[wrist];
    const Vec3 palmar = f.rotation[wrist] * Vec3(0, 1, 0);
    return glm::dot(glm::cross(across, distal), palmar);
  };
  CHECK(chirality(left) * chirality(right) < 0);
  // Same limits per joint; the wrist's box is over the body.
  const Fretboard board;
  const JointLimits l = picking_hand_limits(board), t = table2_limits();
  for (int i = kWristDofs; i < kPoseSize; ++i) CHECK(l.lower[i] == t.lower[i]);
  const GuitarBody body;
  CHECK(-l.upper[pose_index::wrist_position + 2] < body.picking_zone_start(board));
  CHECK(-l.lower[pose_index::wrist_position + 2] > board.scale_length + body.bridge_back);
}

TEST_CASE("legato targets and tapped notes are not plucked; the pluck metric never expects them") {
  Score s;
  s.notes = {tab_note(3, 5, 0.0, 0.25, Technique::hammer_on),    tab_note(3, 7, 0.25, 0.25),
             tab_note(2, 8, 0.5, 0.25, Technique::pull_off),     tab_note(2, 5, 0.75, 0.25),
             tab_note(1, 3, 1.0, 0.25, Technique::slide_legato), tab_note(1, 5, 1.25, 0.5),
             tab_note(2, 7, 1.0, 0.25, Technique::slide_shift),  tab_note(2, 9, 1.25, 0.5),
             tab_note(5, 12, 2.0, 0.5, Technique::tapped),       tab_note(6, 0, 2.5, 0.5)};
  s.sort_notes();
  const std::vector<bool> plucked = plucked_notes(s);
  std::vector<bool> expected;
  for (const Note& n : s.notes)
    expected.push_back(!(n.onset == 0.25 || n.onset == 0.75 || (n.onset == 1.25 && n.string == 1) ||
                         has(n.techniques, Technique::tapped)));
  CHECK(plucked == expected);
  // Performed in both modes: every plucked note plucked, no legato target.
  for (PickingMode mode : {PickingMode::pick, PickingMode::fingers}) {
    const Measured m = measure(s, mode);
    const std::string name = picking_mode_name(mode);
    CAPTURE(name);
    CHECK(m.pluck.targets == 6);
    CHECK(m.pluck.recall == 1.0);
    CHECK(m.pluck.precision == 1.0);
  }
}

TEST_CASE("strums cross the chord's strings in order within a frame; alternate picking") {
  Score s;
  // An E major chord on beat 2 and its "and" at 120 BPM: down, then up.
  const int frets[6] = {0, 0, 1, 2, 2, 0};
  for (double onset : {0.5, 0.75})
    for (int string = 1; string <= 6; ++string)
      s.notes.push_back(tab_note(string, frets[string - 1], onset, 0.25));
  s.sort_notes();
  const Fretboard board;
  const HandSkeleton hand = HandSkeleton::from_hand_length();
  PickingOptions o;
  o.mode = PickingMode::pick;
  const PickingHand picker(s, board, hand, o);
  const auto& strokes = picker.plan().strokes[plectrum_element];
  REQUIRE(strokes.size() == 2);
  CHECK(strokes[0].direction == -1); // down: string 6 first
  CHECK(strokes[1].direction == 1);
  CHECK(strokes[0].t_last() - strokes[0].t_first() >= 0.010);
  CHECK(strokes[0].t_last() - strokes[0].t_first() <= 1.2 / 60 + 1e-12);
  const Measured m = measure(s, PickingMode::pick);
  CHECK(m.pluck.f1 == 1.0);
  // The thumb's pad lies on the plectrum's far face.
  CHECK(picker.grip_error() < 0.001);
  // A single-note line of eighths alternates down, up, down, up.
  Score line;
  for (int k = 0; k < 4; ++k) line.notes.push_back(tab_note(3, 2 + k, 0.25 * k, 0.25));
  const PickingHand alternate(line, board, hand, o);
  const auto& picks = alternate.plan().strokes[plectrum_element];
  REQUIRE(picks.size() == 4);
  for (int k = 0; k < 4; ++k)
    CHECK(picks[static_cast<std::size_t>(k)].direction == (k % 2 ? 1 : -1));
}

TEST_CASE("auto picks fingers for independent voices, else the plectrum") {
  Score s;
  s.notes = {tab_note(6, 0, 0.0, 2.0), tab_note(1, 0, 0.0, 0.5), tab_note(2, 1, 0.5, 0.5),
             tab_note(3, 0, 1.0, 0.5), tab_note(2, 1, 1.5, 0.5)};
  s.notes[0].voice = 1;
  const Fretboard board;
  const HandSkeleton hand = HandSkeleton::from_hand_length();
  CHECK(PickingHand(s, board, hand).mode() == PickingMode::fingers);
  for (Note& n : s.notes) n.voice = 0;
  s.notes[0].duration = 0.5; // no sustained bass either
  CHECK(PickingHand(s, board, hand).mode() == PickingMode::pick);
}

TEST_CASE("a frame of the picking hand allocates nothing") {
  Score s;
  for (int k = 0; k < 16; ++k) s.notes.push_back(tab_note(1 + k % 6, k % 5, 0.2 * k, 0.2));
  const Fretboard board;
  const HandSkeleton hand = HandSkeleton::from_hand_length();
  for (PickingMode mode : {PickingMode::pick, PickingMode::fingers}) {
    PickingOptions o;
    o.mode = mode;
    const PickingHand picker(s, board, hand, o);
    Pose pose{};
    RightHandFrame frame;
    const long before = counting_new::allocations.load();
    for (std::size_t k = 0; k < picker.frame_count(); ++k) picker.frame(k, pose, &frame);
    CHECK(counting_new::allocations.load() - before == 0);
  }
}

TEST_CASE("Table 4 scales: pluck F1, timing, limits and intrusion in both modes") {
  for (const char* key : {"E", "G", "B", "Eb", "Gb", "Bb"}) {
    const Score s =
        read(std::string(FRETHAND_SOURCE_DIR) + "/examples/tabs/scales/" + key + "_major.musicxml");
    for (PickingMode mode : {PickingMode::pick, PickingMode::fingers})
      check_targets(measure(s, mode), std::string(key) + " major");
  }
}

TEST_CASE("repertoire takes: pluck F1, timing, limits and intrusion in both modes") {
  repertoire::RepertoireOptions ro;
  ro.scale = 0.15;
  for (const repertoire::TakeSpec& take : repertoire::build_repertoire(ro)) {
    if (take.split != repertoire::Split::test) continue;
    for (PickingMode mode : {PickingMode::pick, PickingMode::fingers})
      check_targets(measure(take.score, mode), take.name);
  }
}

TEST_CASE("corpus files: pluck F1, timing, limits and intrusion in both modes" *
          doctest::test_suite("corpus")) {
  for (const char* file :
       {"guitarset/03_BN3-119-G_solo.jams", "guitarpro/gp/Bach_Prelude_BWV999.gp",
        "guitarpro/gp/hammer.gp", "guitarpro/gp5/chords.gp5", "guitarpro/gp5/Tabs.gp5",
        "alphatex/notation-legend-formatted.atex"}) {
    const Score s = read(test::corpus_file(file));
    for (PickingMode mode : {PickingMode::pick, PickingMode::fingers})
      check_targets(measure(s, mode), file);
  }
}

namespace {

Score read_text(const std::string& name, const std::string& text) {
  return io::read_score_from_bytes(name, std::vector<std::uint8_t>(text.begin(), text.end()));
}

} // namespace

TEST_CASE("the right hand's marks: alphaTex su/sd/bu and rf, MusicXML pluck and bows, notes JSON") {
  // alphaTex: pick strokes up and down, a brush down, right-hand fingers 1 (p) .. 5 (c).
  const Score tex = read_text("marks.atex", "\\tuning E4 B3 G3 D3 A2 E2 . :8 "
                                            "0.1{rf 2}{su} 0.2{rf 3}{sd} (0.3 0.4){bd} "
                                            "3.6{rf 1} 0.1{rf 4} 0.1{rf 5} 0.2");
  REQUIRE(tex.notes.size() == 8);
  CHECK(tex.notes[0].pick_stroke == PickStroke::up);
  CHECK(tex.notes[0].right_finger == 1);
  CHECK(tex.notes[1].pick_stroke == PickStroke::down);
  CHECK(tex.notes[1].right_finger == 2);
  CHECK(tex.notes[2].pick_stroke == PickStroke::down); // the brush
  CHECK(tex.notes[3].pick_stroke == PickStroke::down);
  CHECK_FALSE(tex.notes[2].right_finger);
  CHECK(tex.notes[4].right_finger == 0);
  CHECK(tex.notes[5].right_finger == 3);
  CHECK(tex.notes[6].right_finger == 4);
  CHECK(tex.notes[7].pick_stroke == PickStroke::none);
  // The notes JSON writes them where set and reads them back.
  const std::string json = io::notes_json(tex);
  CHECK(json.find("\"right_finger\":1,\"pick_stroke\":\"up\"") != std::string::npos);
  const Score back = read_text("marks.notes.json", json);
  REQUIRE(back.notes.size() == tex.notes.size());
  for (std::size_t i = 0; i < back.notes.size(); ++i) {
    CHECK(back.notes[i].pick_stroke == tex.notes[i].pick_stroke);
    CHECK(back.notes[i].right_finger == tex.notes[i].right_finger);
  }
  std::string bad = json;
  bad.replace(bad.find("\"up\""), 4, "\"sideways\"");
  CHECK_THROWS_WITH_AS(read_text("bad.notes.json", bad),
                       doctest::Contains("\"pick_stroke\" must be \"down\", \"up\" or \"none\""),
                       io::ParseError);
  // MusicXML: <pluck> a, <up-bow/>.
  const Score xml = read_text(
      "marks.musicxml",
      "<?xml version=\"1.0\"?><score-partwise version=\"3.1\"><part-list><score-part id=\"P1\">"
      "<part-name>G</part-name></score-part></part-list><part id=\"P1\"><measure number=\"1\">"
      "<attributes><divisions>1</divisions><staff-details><staff-lines>6</staff-lines>"
      "</staff-details></attributes><note><pitch><step>E</step><octave>4</octave></pitch>"
      "<duration>1</duration><notations><technical><up-bow/><pluck>a</pluck><string>1</string>"
      "<fret>0</fret></technical></notations></note></measure></part></score-partwise>");
  REQUIRE(xml.notes.size() == 1);
  CHECK(xml.notes[0].pick_stroke == PickStroke::up);
  CHECK(xml.notes[0].right_finger == 3);
}

TEST_CASE("written pick strokes set the stroke direction; written fingers pluck") {
  const Fretboard board;
  const HandSkeleton hand = HandSkeleton::from_hand_length();
  // Eighths on string 3, all written up strokes, where alternate picking would go down first.
  Score line;
  for (int k = 0; k < 4; ++k) {
    line.notes.push_back(tab_note(3, 2 + k, 0.25 * k, 0.25));
    line.notes.back().pick_stroke = PickStroke::up;
  }
  line.notes[2].pick_stroke = PickStroke::down;
  PickingOptions o;
  o.mode = PickingMode::pick;
  const PickingHand up_picker(line, board, hand, o);
  const auto& picks = up_picker.plan().strokes[plectrum_element];
  REQUIRE(picks.size() == 4);
  CHECK(picks[0].direction == 1);
  CHECK(picks[1].direction == 1);
  CHECK(picks[2].direction == -1);
  CHECK(picks[3].direction == 1);
  CHECK(measure(line, PickingMode::pick).pluck.f1 == 1.0);
  // Written fingers: the thumb on string 2 (the treble: the ring's by default), the ring on
  // string 4 (the thumb's), index and middle repeated on string 1; auto chooses the fingers.
  Score fingers;
  const int strings[5] = {2, 4, 1, 1, 1}, written[5] = {0, 3, 1, 1, 2};
  for (int k = 0; k < 5; ++k) {
    fingers.notes.push_back(tab_note(strings[k], 0, 0.3 * k, 0.3));
    fingers.notes.back().right_finger = written[k];
  }
  const PickingHand picker(fingers, board, hand);
  CHECK(picker.mode() == PickingMode::fingers);
  const auto& plan = picker.plan().strokes;
  CHECK(plan[thumb_element].size() == 1);
  CHECK(plan[index_element].size() == 2);
  CHECK(plan[middle_element].size() == 1);
  REQUIRE(plan[ring_element].size() == 1);
  CHECK(plan[ring_element][0].t_first() == doctest::Approx(0.3));
  CHECK(plan[thumb_element][0].x_first() ==
        doctest::Approx(board.string_x(2, picker.element_target(thumb_element, 0).z)));
  const Measured m = measure(fingers, PickingMode::automatic);
  CHECK(m.pluck.f1 == 1.0);
  CHECK(m.violations == 0);
  // In pick mode a written m plucks with the middle finger (hybrid picking), the rest the pick.
  Score hybrid;
  for (int string : {5, 4, 2}) hybrid.notes.push_back(tab_note(string, 2, 0.5, 0.5));
  hybrid.notes[2].right_finger = 2;
  hybrid.sort_notes();
  const PickingHand mixed(hybrid, board, hand, o);
  CHECK(mixed.plan().strokes[middle_element].size() == 1);
  CHECK(mixed.plan().strokes[plectrum_element].size() == 1);
  CHECK(mixed.plan().strokes[plectrum_element][0].crossings == 2);
  CHECK(measure(hybrid, PickingMode::pick).pluck.f1 == 1.0);
}
