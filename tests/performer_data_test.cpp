// Training data: repertoire and splits, augmentation, capture noise, clean-up
// (paper §4.2 Algorithms 1 and 2, §5.1), take files, MusicXML scale files.
#include <frethand/data/repertoire.hpp>

#include "table2.hpp"

#include <doctest/doctest.h>

#include <map>
#include <set>

using namespace frethand;
using namespace frethand::repertoire;

namespace {

std::vector<std::pair<int, int>> cells(const Score& s) {
  std::vector<std::pair<int, int>> out;
  for (const Note& n : s.notes) out.emplace_back(n.string, n.fret);
  return out;
}

} // namespace

TEST_CASE("repertoire: deterministic, every kind, tempos 60-200 BPM") {
  const auto a = build_repertoire({0.3, 7});
  const auto b = build_repertoire({0.3, 7});
  const auto c = build_repertoire({0.3, 8});
  REQUIRE(a.size() == b.size());
  bool differs = false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    CHECK(a[i].name == b[i].name);
    CHECK(cells(a[i].score) == cells(b[i].score));
    CHECK(a[i].bpm == b[i].bpm);
    if (i < c.size() && (cells(a[i].score) != cells(c[i].score) || a[i].bpm != c[i].bpm))
      differs = true;
  }
  CHECK(differs);
  std::set<std::string> kinds, names;
  for (const auto& t : a) {
    kinds.insert(t.kind);
    names.insert(t.name);
    CHECK(t.bpm >= 60);
    CHECK(t.bpm <= 200);
    CHECK(!t.score.notes.empty());
    for (const Note& n : t.score.notes) {
      CHECK(n.string >= 1);
      CHECK(n.string <= 6);
      CHECK(n.fret >= 0);
      CHECK(n.fret <= kMaxFret);
      CHECK(n.duration > 0);
    }
  }
  CHECK(names.size() == a.size());
  CHECK(kinds == std::set<std::string>{"arpeggio", "chords", "finger_pairs", "legato", "melody",
                                       "random", "scale", "spider", "strummed", "two_note"});
}

TEST_CASE("repertoire: the song kinds in every split, strummed, rested, legato, reproducible") {
  const auto takes = build_repertoire({1.0, 11});
  const std::set<std::string> song = {"strummed", "melody", "legato", "chords_moving",
                                      "arpeggio_picked"};
  const auto family = [](const TakeSpec& t) { return t.name.substr(0, t.name.rfind("_v")); };
  std::map<std::string, std::set<Split>> splits;
  int strums = 0, legato_hopo = 0, legato_slides = 0;
  for (const TakeSpec& t : takes) {
    if (!song.count(family(t))) continue;
    splits[family(t)].insert(t.split);
    CHECK(t.bpm >= 60);
    CHECK(t.bpm <= 180);
    const auto& notes = t.score.notes;
    int lo = kMaxFret, hi = 0;
    for (const Note& n : notes) {
      CHECK(n.fret >= 0);
      CHECK(n.fret <= kMaxFret);
      CHECK(n.duration > 0);
      lo = std::min(lo, n.fret), hi = std::max(hi, n.fret);
    }
    if (t.kind == "strummed") {
      // One strum's strings sound 5-25 ms apart; strums are an eighth (>= 166 ms) apart.
      for (std::size_t i = 1; i < notes.size(); ++i) {
        const double d = notes[i].onset - notes[i - 1].onset;
        if (d < 0.05) {
          CHECK(d >= 0.005 - 1e-9);
          CHECK(d <= 0.025 + 1e-9);
          ++strums;
        }
      }
    }
    if (t.kind == "melody") {
      int rests = 0;
      for (std::size_t i = 1; i < notes.size(); ++i)
        rests += notes[i].onset > notes[i - 1].onset + notes[i - 1].duration + 1e-6;
      CHECK(rests >= 3);
      CHECK(hi - lo >= 8); // positions over the neck
    }
    if (t.kind == "legato") {
      for (const Note& n : notes) {
        legato_hopo += has(n.techniques, Technique::hammer_on | Technique::pull_off);
        legato_slides += has(n.techniques, Technique::slide_legato | Technique::slide_shift);
      }
    }
    if (t.kind != "legato")
      for (const Note& n : notes) CHECK(n.techniques == Technique::none);
  }
  CHECK(strums > 100);
  CHECK(legato_hopo > 20);
  CHECK(legato_slides > 5);
  const std::set<Split> all = {Split::train, Split::validation, Split::test};
  for (const std::string& f : song) CHECK_MESSAGE(splits[f] == all, f);

  // One seed, one repertoire; another seed: new random content, the exercises keep their split.
  const auto again = build_repertoire({1.0, 11});
  const auto other = build_repertoire({1.0, 12});
  REQUIRE(again.size() == takes.size());
  REQUIRE(other.size() == takes.size());
  std::map<std::string, Split> deterministic;
  for (const TakeSpec& t : takes)
    if (t.kind == "scale" || t.kind == "spider" || t.kind == "finger_pairs")
      deterministic[t.content] = t.split;
  int renewed = 0;
  for (std::size_t i = 0; i < takes.size(); ++i) {
    CHECK(cells(again[i].score) == cells(takes[i].score));
    CHECK(again[i].bpm == takes[i].bpm);
    const auto it = deterministic.find(other[i].content);
    if (it != deterministic.end()) CHECK(it->second == other[i].split);
    if (song.count(family(takes[i]))) renewed += cells(other[i].score) != cells(takes[i].score);
  }
  CHECK(renewed == 5 * 7);
}

TEST_CASE("repertoire: splits without leakage, Table 4 keys never in training") {
  const auto takes = build_repertoire({1.0, 3});
  std::map<std::string, Split> content_split;
  std::map<std::vector<std::pair<int, int>>, Split> sequence_split;
  std::set<int> keys;
  std::map<Split, int> per_split;
  for (const auto& t : takes) {
    ++per_split[t.split];
    // One content, one split; identical note sequences never in two splits.
    const auto [it, fresh] = content_split.emplace(t.content, t.split);
    CHECK((fresh || it->second == t.split));
    const auto [jt, fresh2] = sequence_split.emplace(cells(t.score), t.split);
    CHECK((fresh2 || jt->second == t.split));
    if (t.kind == "scale") {
      keys.insert(t.key);
      if (is_table4_key(t.key)) CHECK(t.split != Split::train);
    }
  }
  CHECK(keys.size() == 12);
  CHECK(per_split[Split::train] > per_split[Split::validation]);
  CHECK(per_split[Split::validation] > 0);
  CHECK(per_split[Split::test] > 0);
}

TEST_CASE("repertoire: major scales are major scales, fretted, inside the position box") {
  constexpr int kMajor[7] = {0, 2, 4, 5, 7, 9, 11};
  int playable = 0;
  for (int key = 0; key < 12; ++key) {
    for (int p = 1; p <= 12; ++p) {
      const auto up = major_scale_in_position(key, p, 2);
      if (up.empty()) continue;
      ++playable;
      REQUIRE(up.size() == 15);
      const int root = pitch_of(up[0].string, up[0].fret);
      CHECK(root % 12 == key);
      for (std::size_t i = 0; i < up.size(); ++i) {
        CHECK(pitch_of(up[i].string, up[i].fret) == root + 12 * int(i / 7) + kMajor[i % 7]);
        CHECK(up[i].fret >= std::max(1, p - 1));
        CHECK(up[i].fret <= p + 3);
        if (i > 0) CHECK(up[i].string <= up[i - 1].string); // strings climb towards string 1
      }
    }
    CHECK(first_scale_position(key, 2) > 0); // every key has a two-octave position
  }
  CHECK(playable >= 24);
  // G major in the 2nd position: the textbook pattern.
  const auto g = major_scale_in_position(7, 2, 2);
  REQUIRE(g.size() == 15);
  CHECK(g[0].string == 6);
  CHECK(g[0].fret == 3);
  CHECK(g[14].string == 1);
  CHECK(g[14].fret == 3);
}

TEST_CASE("augmentation: speed factors, reversal, speed scaling keeps notes on their motion") {
  const auto f = speed_factors();
  CHECK(f.front() == doctest::Approx(0.1));
  CHECK(f.back() == doctest::Approx(2.0));
  for (std::size_t i = 1; i < f.size(); ++i) CHECK(f[i] - f[i - 1] == doctest::Approx(0.1));

  // A motion whose pose encodes time: wrist x = t, so a warped sample reveals the source time.
  MotionTake take;
  take.fps = 60;
  take.score = build_repertoire({0.3, 5})[0].score;
  const double end = take.score.end_time() + 0.5;
  for (int k = 0; k <= static_cast<int>(end * 60); ++k) {
    Pose p = rest_pose();
    p[0] = k / 60.0;
    p[3] = std::remainder(3.0 + 0.05 * k, 2 * kPi); // an angle that wraps round +-pi
    take.poses.push_back(p);
  }
  const double last = (take.poses.size() - 1) / 60.0;

  const MotionTake r = reverse_take(take);
  CHECK(r.poses.size() == take.poses.size());
  CHECK(r.poses.front()[0] == doctest::Approx(last));
  const MotionTake rr = reverse_take(r);
  REQUIRE(rr.score.notes.size() == take.score.notes.size());
  for (std::size_t i = 0; i < rr.score.notes.size(); ++i) {
    CHECK(rr.score.notes[i].onset == doctest::Approx(take.score.notes[i].onset));
    CHECK(rr.score.notes[i].fret == take.score.notes[i].fret);
  }

  const MotionTake s = speed_scale_take(take, 42);
  CHECK(s.fps == 60);
  REQUIRE(s.score.notes.size() == take.score.notes.size());
  CHECK(s.poses.size() != take.poses.size());
  // Every note's new onset plays the pose of its old onset (the motion moves with its notes), to
  // within one source frame (interpolation across a change of speed).
  for (std::size_t i = 0; i < s.score.notes.size(); ++i) {
    const double t_new = s.score.notes[i].onset;
    if (t_new * 60 > s.poses.size() - 1) continue;
    CHECK(std::abs(sample_motion(s.poses, 60, t_new)[0] - take.score.notes[i].onset) < 1 / 60.0);
    CHECK(s.score.notes[i].fret == take.score.notes[i].fret);
  }
  // Wrapping angles interpolate the short way round: consecutive frames never jump by ~2 pi.
  for (std::size_t k = 1; k < s.poses.size(); ++k)
    CHECK(std::abs(std::remainder(s.poses[k][3] - s.poses[k - 1][3], 2 * kPi)) < 0.2);
  // Different seeds, different warps; same seed, same warp.
  CHECK(speed_scale_take(take, 43).poses.size() != s.poses.size());
  CHECK(speed_scale_take(take, 42).poses.size() == s.poses.size());
}

// ---- Clean-up (paper §4.2) ----

#include <frethand/data/cleanup.hpp>

#include <fstream>
#include <sstream>

using namespace frethand::cleanup;

TEST_CASE("Savitzky-Golay agrees with scipy.signal.savgol_filter") {
  std::ifstream in(FRETHAND_FIXTURE_DIR "/savgol_scipy.csv");
  REQUIRE(in.good());
  std::string line;
  int cases = 0;
  std::vector<double> x;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string tag, cell;
    std::getline(ss, tag, ',');
    std::getline(ss, cell, ',');
    const int window = std::stoi(cell);
    std::getline(ss, cell, ',');
    const int order = std::stoi(cell);
    std::vector<double> v;
    while (std::getline(ss, cell, ',')) v.push_back(std::stod(cell));
    if (tag == "x") {
      x = v;
      continue;
    }
    ++cases;
    const std::vector<double> y = savgol_filter(x, window, order);
    REQUIRE(y.size() == v.size());
    double worst = 0, scale = 0;
    for (std::size_t i = 0; i < y.size(); ++i) {
      worst = std::max(worst, std::abs(y[i] - v[i]));
      scale = std::max(scale, std::abs(v[i]));
    }
    INFO("window " << window << " order " << order);
    CHECK(worst <= 1e-12 * std::max(1.0, scale));
  }
  CHECK(cases == 10);
  CHECK_THROWS_AS(savgol_filter(std::vector<double>(3, 0.0), 5, 1), std::invalid_argument);
  CHECK_THROWS_AS(savgol_filter(std::vector<double>(9, 0.0), 4, 1), std::invalid_argument);
  CHECK_THROWS_AS(savgol_filter(std::vector<double>(9, 0.0), 5, 5), std::invalid_argument);
}

namespace {

// A fingertip that presses cells at given times (120 fps): hovers 12 mm above its contact
// height, descends and lifts in `move` s along a minimum-jerk curve, travels while lifted.
struct Press {
  double on, off;
  int string, fret;
};

std::vector<Vec3> press_trajectory(const std::vector<Press>& presses, double seconds,
                                   const Fretboard& board, double contact, double move = 0.05) {
  const auto mj = [](double s) {
    s = std::clamp(s, 0.0, 1.0);
    return s * s * s * (10 - 15 * s + 6 * s * s);
  };
  std::vector<Vec3> out;
  for (int k = 0; k <= static_cast<int>(seconds * 120); ++k) {
    const double t = k / 120.0;
    double h = 0.012;
    Vec3 at = board.goal_point(presses[0].string, presses[0].fret);
    for (std::size_t i = 0; i < presses.size(); ++i) {
      const Press& p = presses[i];
      const Vec3 g = board.goal_point(p.string, p.fret);
      if (t >= p.on - move && t <= p.off + move) {
        at = g;
        h = std::min(h, 0.012 *
                            (t < p.on ? 1 - mj((t - p.on + move) / move) : mj((t - p.off) / move)));
      } else if (t > p.off + move && i + 1 < presses.size() && t < presses[i + 1].on - move) {
        const Vec3 next = board.goal_point(presses[i + 1].string, presses[i + 1].fret);
        at = g + (next - g) * mj((t - p.off - move) / (presses[i + 1].on - move - p.off - move));
      }
    }
    out.push_back(Vec3(at.x, contact + h, at.z));
  }
  return out;
}

} // namespace

TEST_CASE("Algorithm 1 additions: a finger that only hovers has no contacts; a jittered hold is "
          "one contact") {
  const Fretboard board;
  const HandSkeleton hand = HandSkeleton::from_hand_length();
  const double contact = hand.pad_radius + board.pressed_height();
  Rng rng(5);
  const auto jitter = [&](std::vector<Vec3> p) {
    for (Vec3& v : p) v += Vec3(rng.normal(), rng.normal(), rng.normal()) * 0.0003;
    return p;
  };
  ContactParams params;
  params.press_height = contact;
  // A free finger moving between 1 and 3 cm over its pressing height: Otsu alone splits its
  // heights into contacts.
  const Vec3 over = board.goal_point(3, 5);
  std::vector<Vec3> hover;
  for (int k = 0; k < 600; ++k)
    hover.push_back(Vec3(over.x, contact + 0.02 + 0.01 * std::sin(k * 0.05), over.z));
  hover = jitter(hover);
  CHECK_FALSE(detect_contacts(hover, ContactParams{}).windows.empty());
  const FingerContacts free_finger = detect_contacts(hover, params);
  CHECK(free_finger.windows.empty());
  // Its heights are not pulled down to the board: its lowest point was not a press.
  for (std::size_t k = 0; k < hover.size(); ++k)
    CHECK(std::abs(free_finger.adjusted[k].y + contact - hover[k].y) < 0.0015); // 5 SD of jitter
  // One press held 4 s: marker jitter must not split it.
  const std::vector<Vec3> hold = jitter(press_trajectory({{0.5, 4.5, 2, 3}}, 5.0, board, contact));
  const std::vector<ContactWindow> w = detect_contacts(hold, params).windows;
  ContactParams split = params;
  split.merge_rise = 0; // Algorithm 1 as printed: the velocity tests fire on the jitter
  CHECK(detect_contacts(hold, split).windows.size() > 1);
  REQUIRE(w.size() == 1);
  CHECK(std::abs(static_cast<double>(w[0].begin) - 60) <= 6);
  CHECK(std::abs(static_cast<double>(w[0].end) - 540) <= 6);
}

TEST_CASE("Algorithm 1 finds synthetic presses under capture noise (P, R >= 0.95)") {
  const Fretboard board;
  const HandSkeleton hand = HandSkeleton::from_hand_length();
  const double contact = hand.pad_radius + board.pressed_height();
  Rng rng(11);
  ContactScore total;
  for (int trial = 0; trial < 12; ++trial) {
    // Notes of 0.1..0.5 s with 0.08..0.3 s gaps (eighths at 200 BPM to half notes at 60).
    // The finger wanders over neighbouring cells (a string or two, a fret or two), now and then
    // shifting position by up to 5 frets.
    std::vector<Press> presses;
    double t = 0.3;
    int string = 3, fret = 5;
    while (t < 20) {
      const double len = 0.1 + 0.4 * rng.uniform();
      presses.push_back(Press{t, t + len, string, fret});
      t += len + 0.08 + 0.22 * rng.uniform();
      string = std::clamp(string + rng.range(-2, 2), 1, 6);
      fret = std::clamp(fret + (rng.uniform() < 0.1 ? rng.range(-5, 5) : rng.range(-2, 2)), 1, 12);
    }
    std::vector<Vec3> clean = press_trajectory(presses, t + 0.3, board, contact);
    std::vector<Fingertips> truth(clean.size());
    for (std::size_t k = 0; k < clean.size(); ++k) truth[k][0] = clean[k];
    // Capture: 0.3 mm jitter, a 2 mm offset, a tilt along the neck, two dropouts.
    std::vector<Vec3> noisy = clean;
    for (std::size_t k = 0; k < noisy.size(); ++k) {
      noisy[k] += Vec3(rng.normal(), rng.normal(), rng.normal()) * 0.0003;
      noisy[k].y += 0.002 + 0.004 * noisy[k].z;
    }
    for (std::size_t k : {noisy.size() / 3, noisy.size() / 2})
      for (std::size_t j = k; j < k + 6; ++j) noisy[j] = Vec3(std::nan(""));
    const FingerContacts found = detect_contacts(noisy);
    const ContactScore s =
        score_contacts(true_contact_windows(truth, 1, board, hand), found.windows);
    CHECK(s.true_contacts == presses.size());
    total += s;
    // Heights inside a contact are 0, outside the (smoothed) captured height minus the minimum.
    for (const ContactWindow& w : found.windows) CHECK(found.adjusted[w.begin].y == 0.0);
  }
  MESSAGE("synthetic presses: contacts P " << total.precision() << " R " << total.recall()
                                           << ", frames P " << total.frame_precision() << " R "
                                           << total.frame_recall());
  CHECK(total.precision() >= 0.95);
  CHECK(total.recall() >= 0.95);
  CHECK(total.frame_precision() >= 0.9);
  CHECK(total.frame_recall() >= 0.9);
}

TEST_CASE(
    "Algorithm 2: one string per contact, snapped, interpolated at fret changes, no overlap") {
  const Fretboard board;
  std::array<FingerContacts, kFingerCount> fingers;
  const Vec3 g35 = board.goal_point(3, 5), g36 = board.goal_point(3, 6);
  const double spacing = board.string_spacing(g35.z);
  Rng rng(5);
  for (auto& f : fingers) {
    f.positions.assign(40, Vec3(0.0, 0.01, 0.0));
    f.adjusted = f.positions;
  }
  // Index: frames 0..29 wobbling across the string by a third of a spacing around string 3,
  // in the zone of fret 5, then (frames 20..29) sliding into fret 6.
  for (std::size_t k = 0; k < 30; ++k) {
    const double z = k < 20 ? g35.z + 0.003 * (rng.uniform() - 0.5) : g36.z;
    fingers[0].positions[k] =
        Vec3(board.string_x(3, z) + spacing * (rng.uniform() - 0.5) / 1.5, 0.0, z);
  }
  fingers[0].windows = {ContactWindow{0, 30}};
  // Middle: frames 5..14 on the same cell (3, 5) as the index: moved up one fret.
  for (std::size_t k = 5; k < 15; ++k) fingers[1].positions[k] = g35;
  fingers[1].windows = {ContactWindow{5, 15}};
  // Ring: frames 32..39 on (3, 5) after the index let go: stays.
  for (std::size_t k = 32; k < 40; ++k) fingers[2].positions[k] = g35;
  fingers[2].windows = {ContactWindow{32, 40}};
  adjust_contact_positions(fingers, board);

  for (std::size_t k = 0; k < 20; ++k) {
    CHECK(fingers[0].adjusted[k].x == doctest::Approx(g35.x));
    CHECK(fingers[0].adjusted[k].z == doctest::Approx(g35.z));
    CHECK(fingers[0].adjusted[k].y == 0.0);
  }
  // The last P0 frame is 19, the first P1 (fret 6) frame 20: one step of interpolation.
  CHECK(fingers[0].adjusted[20].z == doctest::Approx(g36.z));
  CHECK(fingers[0].adjusted[29].z == doctest::Approx(g36.z));
  const Vec3 g46 = board.goal_point(3, 6);
  for (std::size_t k = 5; k < 15; ++k) CHECK(fingers[1].adjusted[k].z == doctest::Approx(g46.z));
  for (std::size_t k = 32; k < 40; ++k) CHECK(fingers[2].adjusted[k].z == doctest::Approx(g35.z));
  // Outside windows nothing moved.
  CHECK(fingers[1].adjusted[0].y == doctest::Approx(0.01));
}

TEST_CASE("labels: threshold T over the contact height, highest fret per string") {
  const Fretboard board;
  const double h = 0.0089;
  Fingertips tips;
  tips[0] = board.goal_point(2, 3) + Vec3(0, h - board.pressed_height(), 0);
  tips[1] = board.goal_point(2, 5) + Vec3(0, h - board.pressed_height() + 0.0004, 0);
  tips[2] = board.goal_point(4, 7) + Vec3(0, h - board.pressed_height() + 0.0006, 0); // above T
  tips[3] = board.goal_point(6, 1) + Vec3(0, h - board.pressed_height() - 0.001, 0);
  const FrameLabel l = label_frame(tips, board, h, 0.0005);
  CHECK(l.frets.fret[1] == 5); // string 2: middle on fret 5 beats index on fret 3
  CHECK(l.finger[1] == 2);
  CHECK(l.frets.fret[3] == 0);
  CHECK(l.frets.fret[5] == 1);
  CHECK(l.finger[5] == 4);
  CHECK(l.frets.count() == 2);
}

TEST_CASE("gap filling") {
  const double nan = std::nan("");
  std::vector<Vec3> p = {Vec3(nan), Vec3(1, 2, 3), Vec3(nan), Vec3(nan), Vec3(4, 5, 6), Vec3(nan)};
  p = fill_gaps(p);
  CHECK(p[0].x == 1);
  CHECK(p[2].x == doctest::Approx(2));
  CHECK(p[3].y == doctest::Approx(4));
  CHECK(p[5].z == 6);
  CHECK_THROWS_AS(fill_gaps(std::vector<Vec3>(3, Vec3(nan))), std::invalid_argument);
}

// ---- Table 4 scale files (examples/tabs/scales/) ----

#include <frethand/io/reader.hpp>
#include <frethand/io/tab_writer.hpp>

TEST_CASE("Table 4 scale MusicXML files: reproducible, read back, pitches spelled right") {
  constexpr int kStep[7] = {0, 2, 4, 5, 7, 9, 11};
  for (int key : kTable4Keys) {
    const std::string name = std::string(kKeyNames[key]) + "_major";
    INFO(name);
    const std::string path = FRETHAND_SOURCE_DIR "/examples/tabs/scales/" + name + ".musicxml";
    std::ifstream in(path);
    REQUIRE(in.good());
    std::stringstream text;
    text << in.rdbuf();
    // The committed file is exactly what the writer makes (`frethand scales` at 100 BPM).
    const Score want = table4_scale(key, 100);
    io::TabWriteOptions opt;
    opt.title = std::string(kKeyNames[key]) + " major scale";
    opt.key_fifths = kKeyFifths[key];
    CHECK(io::write_musicxml_tab(want, opt) == text.str());
    // The MusicXML reader gives the scale back: 29 fretted eighths, two octaves up and down.
    const Score got = io::read_score(path);
    REQUIRE(got.notes.size() == 29);
    CHECK(got.initial_bpm() == doctest::Approx(100));
    for (std::size_t i = 0; i < got.notes.size(); ++i) {
      CHECK(got.notes[i].string == want.notes[i].string);
      CHECK(got.notes[i].fret == want.notes[i].fret);
      CHECK(got.notes[i].fret >= 1);
      CHECK(got.notes[i].onset == doctest::Approx(0.3 * double(i)));
      CHECK(got.notes[i].duration == doctest::Approx(0.3));
    }
    // Written pitches: each <pitch> is the string's tuning plus the fret, on the key's letters.
    const std::string xml = text.str();
    std::size_t at = 0, i = 0;
    std::set<char> letters;
    while ((at = xml.find("<pitch><step>", at)) != std::string::npos && i < want.notes.size()) {
      const char step = xml[at + 13];
      int alter = 0;
      const std::size_t end = xml.find("</pitch>", at);
      const std::size_t a = xml.find("<alter>", at);
      if (a < end) alter = std::stoi(xml.substr(a + 7));
      const int octave = std::stoi(xml.substr(xml.find("<octave>", at) + 8));
      const int midi = 12 * (octave + 1) + kStep[std::string("CDEFGAB").find(step)] + alter;
      CHECK(midi == pitch_of(want.notes[i].string, want.notes[i].fret));
      if (i < 7) letters.insert(step);
      ++i, at = end;
    }
    CHECK(i == want.notes.size());
    CHECK(letters.size() == 7); // one octave of a major scale uses every letter once
  }
  Score bad = table4_scale(4, 100);
  bad.notes[3].string = 7; // not on the six-string neck
  CHECK_THROWS_AS(io::write_musicxml_tab(bad), std::invalid_argument);
}

// ---- The whole pipeline on the procedural performer ----

#include <frethand/data/take_file.hpp>

TEST_CASE("noisy performer takes: Algorithm 1 recovers the true contacts, cleaned poses valid") {
  const Fretboard board;
  const HandSkeleton hand = HandSkeleton::from_hand_length();
  ContactScore total;
  int checked = 0;
  std::map<std::string, ContactScore> by_kind;
  for (const TakeSpec& spec : build_repertoire({0.1, 21})) {
    // Every kind (single notes, two-note chords, chords, arpeggios), two scale keys.
    if (spec.kind == "scale" && spec.key % 6 != 0) continue;
    ProceduralOptions po;
    po.fps = 120;
    const Performance perf = perform_procedural(spec.score, board, hand, po);
    const CaptureTake cap = simulate_capture(perf.poses, 120, hand, CaptureNoise{}, spec.seed);
    CHECK(cap.dropout_frames > 0);
    const CleanupResult clean = clean_take(cap.poses, cap.fingertips, board, hand);
    ContactScore s;
    for (int f = 1; f <= kFingerCount; ++f)
      s += score_contacts(true_contact_windows(cap.truth_fingertips, f, board, hand),
                          clean.contacts[static_cast<std::size_t>(f - 1)].windows);
    total += s;
    by_kind[spec.kind] += s;
    // The clean-up clamps and solves IK with table2_limits(): count against the Table 2 numbers.
    int violations = 0;
    for (const Pose& p : clean.poses) violations += table2::violations(p);
    CHECK(violations == 0);
    ++checked;
  }
  MESSAGE(checked << " noisy performer takes: contacts P " << total.precision() << " R "
                  << total.recall() << " (" << total.true_contacts << " true), frames P "
                  << total.frame_precision() << " R " << total.frame_recall());
  for (const auto& [kind, s] : by_kind)
    MESSAGE(kind << ": contacts P " << s.precision() << " R " << s.recall() << " ("
                 << s.true_contacts << " true)");
  CHECK(by_kind.size() == 10);
  CHECK(total.precision() >= 0.95);
  CHECK(total.recall() >= 0.95);
  CHECK(total.frame_precision() >= 0.9);
  CHECK(total.frame_recall() >= 0.9);
}

TEST_CASE("the procedural teacher plays the song kinds (note F1 >= 0.9 on one take at least)") {
  // A barre presses more strings than its one fingertip contact counts, so not every take of the
  // strummed and picked kinds reaches 0.9; the best one must. The moving chords (chords_moving),
  // mostly barres, stay below 0.9 and are not checked.
  const Fretboard board;
  const HandSkeleton hand = HandSkeleton::from_hand_length();
  std::map<std::string, double> best;
  for (const TakeSpec& spec : build_repertoire({1.0, 3})) {
    const std::string family = spec.name.substr(0, spec.name.rfind("_v"));
    if (family != "strummed" && family != "melody" && family != "legato" &&
        family != "arpeggio_picked")
      continue;
    if (best[family] >= 0.9) continue;
    const Performance perf = perform_procedural(spec.score, board, hand);
    const double f1 = evaluate_poses(perf.poses, perf.fps, spec.score, board, hand, table2_limits())
                          .accuracy.f1();
    best[family] = std::max(best[family], f1);
  }
  REQUIRE(best.size() == 4);
  for (const auto& [family, f1] : best) CHECK_MESSAGE(f1 >= 0.9, family << ": best F1 " << f1);
}
