// A tabbed note for test scores: string, fret, onset and duration (seconds), techniques; every
// other field as Note's defaults.
#pragma once

#include <frethand/plan/score.hpp>

namespace frethand::test {

inline Note tab_note(int string, int fret, double onset, double duration,
                     Technique techniques = Technique::none) {
  Note n;
  n.string = string;
  n.fret = fret;
  n.onset = onset;
  n.duration = duration;
  n.techniques = techniques;
  return n;
}

} // namespace frethand::test
