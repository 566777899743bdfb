// Exporters (frethand::io): animation out of frethand. One function per format.
#pragma once

#include <frethand/fretboard.hpp>
#include <frethand/hand.hpp>
#include <frethand/score.hpp>

#include <ostream>
#include <vector>

namespace frethand::io {

// CSV, one row per frame (header row first):
//   time | the 31 pose values (hand.hpp order) | fingertip pad centres of index..little (x,y,z)
//   | goal fret per string 1..6 (0 = none) | contacted fret per string 1..6 (metrics.hpp)
void write_csv(std::ostream& out, const std::vector<Pose>& poses, double fps, const Score& score,
               const Fretboard& board, const HandSkeleton& hand);

} // namespace frethand::io
