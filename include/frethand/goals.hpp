// Goals: what the fretting hand must press, per frame (DESIGN §1 "GoalTrack", paper §5.2).
//
// The goal set of a frame at time t holds the (string, fret) of every fretted, sounding note:
// onset <= t < onset + duration; open strings, dead notes and tapped notes are not goals
// (DESIGN §3). If two notes on one string overlap, the highest fret is the one that sounds.
// Goal features (paper §5.2): per frame 12 numbers, (x, z) of the goal point of strings 1..6 in
// the fretboard frame, zero where a string has no goal; the network sees N_g frames from t on.
#pragma once

#include <frethand/fretboard.hpp>
#include <frethand/score.hpp>

#include <array>
#include <cmath>
#include <cstddef>
#include <vector>

namespace frethand {

constexpr int kMaxStrings = 8;  // readers accept up to 8 strings (7- and 8-string guitars)
constexpr int kGoalStrings = 6; // the network's goal features cover strings 1..6 (§5.2)
constexpr int kGoalFeaturesPerFrame = 2 * kGoalStrings;

// Fret per string (index 0 = string 1); 0 = no goal / no contact on that string.
struct FretSet {
  std::array<int, kMaxStrings> fret{};
  bool empty() const {
    for (int f : fret)
      if (f > 0) return false;
    return true;
  }
  int count() const {
    int n = 0;
    for (int f : fret) n += f > 0;
    return n;
  }
  // Keep the highest fret per string (the one that sounds).
  void add(int string, int f) {
    if (string >= 1 && string <= kMaxStrings && f > fret[string - 1]) fret[string - 1] = f;
  }
  bool operator==(const FretSet& o) const { return fret == o.fret; }
};

// Goal set at time t (linear in the number of notes; use GoalTrack for whole takes).
inline FretSet goals_at(const Score& score, double t) {
  FretSet g;
  for (const Note& n : score.notes)
    if (n.is_fretting_goal() && n.onset <= t && t < n.onset + n.duration) g.add(n.string, n.fret);
  return g;
}

// Goal features of one goal set into out[12] (paper §5.2): (x, z) of the goal point of strings
// 1..6, zero where a string has no goal.
inline void goal_features(const FretSet& g, const Fretboard& board, float* out) {
  for (int s = 1; s <= kGoalStrings; ++s) {
    float* xz = out + 2 * (s - 1);
    if (g.fret[s - 1] > 0 && s <= board.string_count()) {
      const Vec3 p = board.goal_point(s, g.fret[s - 1]);
      xz[0] = static_cast<float>(p.x);
      xz[1] = static_cast<float>(p.z);
    } else {
      xz[0] = xz[1] = 0.0f;
    }
  }
}

// Per-frame goal sets of a score sampled at fps: frame k is at time k / fps.
class GoalTrack {
public:
  GoalTrack() = default;
  GoalTrack(const Score& score, double fps, double extra_seconds = 0.0) : fps_(fps) {
    const std::size_t frames =
        static_cast<std::size_t>(std::ceil((score.end_time() + extra_seconds) * fps)) + 1;
    sets_.assign(frames, FretSet{});
    for (const Note& n : score.notes) {
      if (!n.is_fretting_goal()) continue;
      // Frames k with onset <= k/fps < onset + duration.
      const auto first = static_cast<std::size_t>(std::max(0.0, std::ceil(n.onset * fps - 1e-9)));
      for (std::size_t k = first; k < frames && k / fps < n.onset + n.duration - 1e-12; ++k)
        sets_[k].add(n.string, n.fret);
    }
  }

  double fps() const { return fps_; }
  std::size_t frame_count() const { return sets_.size(); }
  const FretSet& at(std::size_t frame) const {
    static constexpr FretSet none{};
    return frame < sets_.size() ? sets_[frame] : none;
  }

  // Goal features of one frame into out[12] (goal_features above).
  void frame_features(std::size_t frame, const Fretboard& board, float* out) const {
    goal_features(at(frame), board, out);
  }

private:
  double fps_ = 60.0;
  std::vector<FretSet> sets_;
};

} // namespace frethand
