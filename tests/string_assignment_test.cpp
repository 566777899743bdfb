// String assignment (plan/string_assignment.hpp): pitch-only notes get the places a guitarist
// would choose, chords stay within the fingering planner's reach, legato stays on its string,
// capo and tuning are honoured, unplaceable notes are reported, long pieces are fast.
#include <frethand/plan/fingering.hpp>
#include <frethand/plan/string_assignment.hpp>

#include <doctest/doctest.h>

#include <chrono>
#include <random>
#include <set>
#include <utility>
#include <vector>

using namespace frethand;

namespace {

Note pitched(int pitch, double onset, double duration = 0.5) {
  Note n;
  n.string = 0;
  n.fret = 0;
  n.pitch = pitch;
  n.onset = onset;
  n.duration = duration;
  return n;
}

Score melody(const std::vector<int>& pitches, double step = 0.5) {
  Score s;
  for (std::size_t i = 0; i < pitches.size(); ++i)
    s.notes.push_back(pitched(pitches[i], step * static_cast<double>(i), step));
  return s;
}

Score chord(const std::vector<int>& pitches) {
  Score s;
  for (int p : pitches) s.notes.push_back(pitched(p, 0, 1));
  return s;
}

// (string, fret) per note, in the score's (onset, string) order.
std::vector<std::pair<int, int>> places(const Score& s) {
  std::vector<std::pair<int, int>> out;
  for (const Note& n : s.notes) out.emplace_back(n.string, n.fret);
  return out;
}

// Every note on a string of its tuning at its own pitch, no two notes of one onset on one
// string, and every event fingered by the planner.
void check_playable(const Score& s) {
  for (std::size_t i = 0; i < s.notes.size(); ++i) {
    const Note& n = s.notes[i];
    REQUIRE(n.has_tab());
    CHECK(tab_pitch(s, n) == n.pitch);
    for (std::size_t j = i + 1; j < s.notes.size() && s.notes[j].onset - n.onset <= kSameOnset; ++j)
      CHECK(s.notes[j].string != n.string);
  }
  CHECK(plan_fingering(s).unplayable.empty());
}

} // namespace

TEST_CASE("string assignment: a C major scale in the first position, with its open strings") {
  Score s = melody({48, 50, 52, 53, 55, 57, 59, 60});
  const StringAssignmentReport r = assign_strings(s);
  CHECK(r.placed == 8);
  CHECK(r.dropped.empty());
  const std::vector<std::pair<int, int>> want = {{5, 3}, {4, 0}, {4, 2}, {4, 3},
                                                 {3, 0}, {3, 2}, {2, 0}, {2, 1}};
  CHECK(places(s) == want);
  check_playable(s);
}

TEST_CASE("string assignment: open chords take their usual shapes") {
  const std::vector<std::pair<std::vector<int>, std::vector<std::pair<int, int>>>> shapes = {
      // E major, A minor, C major, G major, D major (sorted by string as the score is)
      {{40, 47, 52, 56, 59, 64}, {{1, 0}, {2, 0}, {3, 1}, {4, 2}, {5, 2}, {6, 0}}},
      {{45, 52, 57, 60, 64}, {{1, 0}, {2, 1}, {3, 2}, {4, 2}, {5, 0}}},
      {{48, 52, 55, 60, 64}, {{1, 0}, {2, 1}, {3, 0}, {4, 2}, {5, 3}}},
      {{43, 47, 50, 55, 59, 67}, {{1, 3}, {2, 0}, {3, 0}, {4, 0}, {5, 2}, {6, 3}}},
      {{50, 57, 62, 66}, {{1, 2}, {2, 3}, {3, 2}, {4, 0}}},
  };
  for (const auto& [pitches, want] : shapes) {
    Score s = chord(pitches);
    assign_strings(s);
    CHECK(places(s) == want);
    check_playable(s);
  }
}

TEST_CASE("string assignment: random playable chord progressions come back playable") {
  std::mt19937 rng(7);
  for (int piece = 0; piece < 20; ++piece) {
    Score s;
    for (int e = 0; e < 40; ++e) {
      // A shape the planner fingers: up to four strings pressed within frets p..p+3, some open.
      const int p = std::uniform_int_distribution<int>(1, 12)(rng);
      std::vector<int> strings = {1, 2, 3, 4, 5, 6};
      std::shuffle(strings.begin(), strings.end(), rng);
      const int count = std::uniform_int_distribution<int>(1, 4)(rng);
      for (int i = 0; i < count; ++i) {
        Note n;
        n.string = strings[static_cast<std::size_t>(i)];
        n.fret = std::uniform_int_distribution<int>(0, 4)(rng) == 0
                     ? 0
                     : p + std::uniform_int_distribution<int>(0, 3)(rng);
        n.onset = 0.25 * e;
        n.duration = 0.25;
        s.notes.push_back(n);
      }
    }
    s.sort_notes();
    if (!plan_fingering(s).unplayable.empty()) continue; // two notes on one finger's fret
    for (Note& n : s.notes) n.pitch = tab_pitch(s, n);
    StringAssignmentOptions o;
    o.reassign_all = true;
    const StringAssignmentReport r = assign_strings(s, o);
    CHECK(r.dropped.empty());
    check_playable(s);
  }
}

TEST_CASE("string assignment: a hammer-on stays on its string, a high run stays in position") {
  // G3 hammered to A3: on the G string (open, then fret 2) rather than D string fret 5 to 7.
  Score s = melody({50, 55, 57});
  s.notes[1].techniques = Technique::hammer_on;
  assign_strings(s);
  CHECK(s.notes[1].string == s.notes[2].string);
  // The same notes with the hammer-on from a D string note kept on the D string.
  Score t = melody({52, 55, 57});
  t.notes[0].string = 4, t.notes[0].fret = 2; // E3 written on the D string
  t.notes[1].techniques = Technique::hammer_on;
  t.notes[1].string = 4, t.notes[1].fret = 5; // hammered from the D string's fret 5 ...
  t.notes[2].techniques = Technique::none;    // ... to a pitch-only A3
  assign_strings(t);
  CHECK(t.notes[2].string == 4);
  CHECK(t.notes[2].fret == 7);
  // A hammer-on's next note is the first later one above it: a lower note between them goes to
  // another string.
  Score later = melody({76, 74, 77}, 0.125);
  later.notes[0].techniques = Technique::hammer_on;
  assign_strings(later);
  CHECK(later.notes[0].string == later.notes[2].string);
  CHECK(later.notes[1].string != later.notes[0].string);
  // A bend needs a pressed string: B3 bent is not the open B string.
  Score bend = melody({59});
  bend.notes[0].techniques = Technique::bend;
  assign_strings(bend);
  CHECK(bend.notes[0].fret > 0);
  // A power chord G2 + D3 on neighbouring strings, not the open D with the A string left out.
  Score power = chord({43, 50});
  assign_strings(power);
  CHECK(std::abs(power.notes[0].string - power.notes[1].string) == 1);
  // A fast E5 F#5 G5 A5 B5, above the open position: no jumps between neighbouring notes.
  Score high = melody({76, 78, 79, 81, 83}, 0.25);
  assign_strings(high);
  check_playable(high);
  for (std::size_t i = 1; i < high.notes.size(); ++i)
    CHECK(std::abs(high.notes[i].fret - high.notes[i - 1].fret) <= 3);
}

TEST_CASE("string assignment: notes that still sound keep their strings") {
  // A held A2 bass under a melody that could use the A string: the melody goes elsewhere.
  Score s;
  s.notes.push_back(pitched(45, 0, 2.0));
  for (int i = 0; i < 4; ++i) s.notes.push_back(pitched(48 + 2 * i, 0.5 * i + 0.25, 0.5));
  assign_strings(s);
  const Note* bass = nullptr;
  for (const Note& n : s.notes)
    if (n.pitch == 45) bass = &n;
  REQUIRE(bass);
  for (const Note& n : s.notes)
    if (&n != bass) CHECK(n.string != bass->string);
  check_playable(s);
}

TEST_CASE("string assignment: capo, tuning and the fret range") {
  // Capo at 2: frets are written from the capo, as Guitar Pro writes them; its open strings are
  // fret 0 and every pitch is its string's open pitch + 2 + fret.
  Score s = melody({42, 47, 52, 57, 61, 66, 49});
  StringAssignmentOptions capo;
  capo.capo = 2;
  assign_strings(s, capo);
  CHECK(s.track_capos == std::vector<int>{2});
  for (const Note& n : s.notes) CHECK(n.pitch == tab_pitch(s, n));
  CHECK(s.notes.front().string == 6); // F#2: the low E string at the capo
  CHECK(s.notes.front().fret == 0);
  // The hand presses from the nut: the capo's open strings stay open, fret f is pressed at 2 + f.
  Score pressed = s;
  frets_from_nut(pressed);
  CHECK(pressed.track_capos.empty());
  for (std::size_t i = 0; i < s.notes.size(); ++i) {
    CHECK(pressed.notes[i].pitch == s.notes[i].pitch);
    CHECK(pressed.notes[i].fret == (s.notes[i].fret ? s.notes[i].fret + 2 : 0));
    CHECK(pressed.notes[i].is_fretting_goal() == (s.notes[i].fret > 0));
  }
  // A tab written for another capo is placed again; the file's capo stays where none is given.
  Score recapo = melody({});
  Note a2;
  a2.string = 6, a2.fret = 5, a2.duration = 1; // A2 without a capo
  recapo.notes = {a2};
  StringAssignmentOptions capo3;
  capo3.capo = 3;
  assign_strings(recapo, capo3);
  CHECK(places(recapo) == std::vector<std::pair<int, int>>{{6, 2}}); // G2 (capo) + 2 = A2
  CHECK(recapo.notes[0].pitch == 45);
  CHECK(recapo.track_capos == std::vector<int>{3});
  recapo.notes.push_back(pitched(50, 1)); // D3 from its pitch, with the capo the score has
  assign_strings(recapo);
  CHECK(recapo.track_capos == std::vector<int>{3});
  CHECK(recapo.notes[0].fret == 2); // the tab that fits is kept
  for (const Note& n : recapo.notes) CHECK(tab_pitch(recapo, n) == n.pitch);
  // Drop D: the low D is the sixth string open, and a tab in standard tuning is placed again.
  Score d = melody({38, 45});
  d.notes.push_back(d.notes.back());
  d.notes.back().onset = 2, d.notes.back().string = 6, d.notes.back().fret = 5; // A2 as tabbed
  d.notes.back().pitch = -1;
  StringAssignmentOptions drop_d;
  drop_d.tuning = {64, 59, 55, 50, 45, 38};
  assign_strings(d, drop_d);
  CHECK(d.tuning == drop_d.tuning);
  CHECK(places(d) == std::vector<std::pair<int, int>>{{6, 0}, {5, 0}, {5, 0}});
  CHECK(d.notes.back().pitch == 45);
  // A tab that fits is kept unless asked otherwise.
  Score kept = melody({});
  Note tabbed;
  tabbed.string = 6, tabbed.fret = 5, tabbed.duration = 1;
  kept.notes = {tabbed, pitched(50, 1)};
  assign_strings(kept);
  CHECK(kept.notes[0].string == 6);
  CHECK(kept.notes[0].fret == 5);
  StringAssignmentOptions all;
  all.reassign_all = true;
  assign_strings(kept, all);
  CHECK(kept.notes[0].string == 5); // A2 on the open A string
  CHECK(kept.notes[0].fret == 0);
  CHECK_THROWS_AS(assign_strings(kept,
                                 [] {
                                   StringAssignmentOptions bad;
                                   bad.capo = 30;
                                   return bad;
                                 }()),
                  std::invalid_argument);
}

TEST_CASE("string assignment: unplaceable notes are dropped and reported") {
  Score s = melody({30, 64, 120});
  s.notes.push_back(pitched(-1, 3));
  const StringAssignmentReport r = assign_strings(s);
  CHECK(s.notes.size() == 1);
  CHECK(s.notes[0].pitch == 64);
  REQUIRE(r.dropped.size() == 3);
  std::set<int> dropped;
  for (const DroppedNote& d : r.dropped) {
    dropped.insert(d.note.pitch);
    CHECK(!d.reason.empty());
  }
  CHECK(dropped == std::set<int>{-1, 30, 120});
  // Seven notes at once on six strings: one goes, the chord's outer voices stay.
  Score c = chord({40, 45, 50, 55, 59, 64, 52});
  const StringAssignmentReport rc = assign_strings(c);
  CHECK(c.notes.size() == 6);
  REQUIRE(rc.dropped.size() == 1);
  CHECK(rc.dropped[0].note.pitch != 40);
  CHECK(rc.dropped[0].note.pitch != 64);
  check_playable(c);
}

TEST_CASE("string assignment: 20,000 notes in well under two seconds") {
  std::mt19937 rng(3);
  Score s;
  for (int i = 0; i < 20000; ++i) {
    // A wandering melody with a power chord (root, fifth, octave) every eighth note.
    const double t = 0.125 * i;
    const int root = std::uniform_int_distribution<int>(40, 76)(rng);
    s.notes.push_back(pitched(root, t, 0.125));
    if (i % 8 == 0) {
      s.notes.push_back(pitched(root + 7, t, 0.125));
      s.notes.push_back(pitched(root + 12, t, 0.125));
      i += 2;
    }
  }
  const auto start = std::chrono::steady_clock::now();
  const StringAssignmentReport r = assign_strings(s);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  MESSAGE("20,000 notes placed in " << seconds << " s");
  CHECK(r.dropped.empty());
  CHECK(r.placed == s.notes.size());
#ifdef NDEBUG
  CHECK(seconds < 2.0);
#endif
  check_playable(s);
}
