// Score time in quarter notes → seconds through a stepwise tempo map (tempo changes take effect
// at their quarter position, as alphaTab's MIDI generator and Guitar Pro play them).
#pragma once

#include <frethand/plan/score.hpp>

#include <vector>

namespace frethand::io {

class TempoMap {
public:
  // `default_bpm` holds from quarter 0 until the first change.
  explicit TempoMap(double default_bpm = 120.0);
  // Adds a change at `quarter` (>= 0). A later change at the same position replaces it.
  void add(double quarter, double bpm);
  double seconds(double quarter) const;
  bool has_changes() const { return explicit_; }
  // The map as Score::tempo_map (time in seconds, quarter position, bpm).
  std::vector<TempoChange> to_score() const;

private:
  struct Step {
    double quarter;
    double bpm;
  };
  std::vector<Step> steps_; // sorted by quarter; steps_[0].quarter == 0
  bool explicit_ = false;
};

// Tempo limits every reader enforces, so that a hostile file cannot make time infinite or NaN.
inline constexpr double kMinBpm = 1.0;
inline constexpr double kMaxBpm = 2000.0;
// The longest a score may last, in seconds (JAMS, notes JSON and MIDI times; over 11 days).
inline constexpr double kMaxSeconds = 1e6;

} // namespace frethand::io
