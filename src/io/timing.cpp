#include "timing.hpp"

#include <algorithm>

namespace frethand::io {

TempoMap::TempoMap(double default_bpm) : steps_{{0.0, default_bpm}} {}

void TempoMap::add(double quarter, double bpm) {
  explicit_ = true;
  const auto at = std::lower_bound(steps_.begin(), steps_.end(), quarter,
                                   [](const Step& s, double q) { return s.quarter < q; });
  if (at != steps_.end() && at->quarter == quarter)
    at->bpm = bpm;
  else
    steps_.insert(at, Step{quarter, bpm});
}

double TempoMap::seconds(double quarter) const {
  double t = 0;
  for (std::size_t i = 0; i < steps_.size(); ++i) {
    const double end = i + 1 < steps_.size() ? steps_[i + 1].quarter : quarter;
    if (quarter <= end || i + 1 == steps_.size())
      return t + (quarter - steps_[i].quarter) * 60.0 / steps_[i].bpm;
    t += (end - steps_[i].quarter) * 60.0 / steps_[i].bpm;
  }
  return t;
}

std::vector<TempoChange> TempoMap::to_score() const {
  std::vector<TempoChange> out;
  for (const Step& s : steps_) {
    if (!out.empty() && out.back().bpm == s.bpm) continue; // a repeated tempo is no change
    out.push_back(TempoChange{seconds(s.quarter), s.quarter, s.bpm});
  }
  return out;
}

} // namespace frethand::io
