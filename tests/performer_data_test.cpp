// Training data side of issue 4: repertoire and splits, augmentation, capture noise, clean-up
// (paper §4.2 Algorithms 1 and 2, §5.1), take files, MusicXML scale files.
#include <frethand/repertoire.hpp>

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
  CHECK(kinds == std::set<std::string>{"arpeggio", "chords", "finger_pairs", "random", "scale",
                                       "spider", "two_note"});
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
