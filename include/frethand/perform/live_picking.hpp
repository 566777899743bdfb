// The picking hand of live notes (`frethand live`): notes arrive one at a time, as the
// Synthesizer schedules them, and the hand plucks them with PickingHand's strokes.
//
//   notes    a note with a tab joins at once; a pitch-only note waits, under the id the
//            Synthesizer gave it, until its live placement is final (place(): the string the
//            fretting hand plays it on), an unplaced one is dropped
//   setup    start() sets the hand up on the notes known by then: --picking auto decides there,
//            so a run decides the same from a file or from standard input
//   window   the notes that can still shape a stroke, in storage fixed at construction
//            (`capacity` notes): all that wait ahead and those that ended within `history`
//            seconds; older ones go once a plan without them plays every stroke to come as the
//            window's does (else a fresh plan could turn the pick round mid-stroke, or move an
//            element that hovers where its last stroke left it). The first frame after new
//            notes plans the window again (PickingHand::replan, whose plan allocates its
//            strokes: a bounded window, so bounded work); every other frame only evaluates the
//            plan, without allocating
//
// A stroke is planned from the notes known when its frame is computed: one whose next note comes
// later than that glides towards it from where it hovers once it is known.
#pragma once

#include <frethand/perform/picking.hpp>
#include <frethand/perform/synthesizer.hpp>

#include <algorithm>
#include <cstddef>
#include <optional>
#include <vector>

namespace frethand {

class LivePicking {
public:
  // `tempo_map`: the tempo the notes' beats are read in (pick directions, strum spread; empty:
  // 120 BPM).
  LivePicking(const Fretboard& board, const HandSkeleton& hand, const PickingOptions& options,
              const std::vector<TempoChange>& tempo_map = {}, std::size_t capacity = 512,
              double history = 4.0)
      : board_(board), hand_(hand), options_(options), capacity_(capacity), history_(history) {
    window_.tuning = board.tuning;
    window_.tempo_map = tempo_map;
    window_.notes.reserve(capacity);
    waiting_.reserve(capacity);
  }

  // Schedules `n` on `synth` (Synthesizer::schedule(note), whose answer it returns) and takes
  // it in: a note the fretting hand refuses is not plucked either.
  bool schedule(Synthesizer& synth, const Note& n) {
    std::optional<LiveDecision> own; // the note itself may be final at once (late)
    const bool scheduled = synth.schedule(n, [&](const LiveDecision& d) {
      if (d.id == synth.last_live_id())
        own = d;
      else
        place(d);
    });
    if (!scheduled) return false;
    add(n, synth.last_live_id());
    if (own) place(*own);
    return true;
  }
  // synth.step(), placing the pitch-only notes whose placement it makes final.
  const SynthFrame& step(Synthesizer& synth) {
    return synth.step([this](const LiveDecision& d) { place(d); });
  }
  // Notes left unplucked because the window was full.
  std::size_t dropped() const { return dropped_; }
  // Notes in the window now.
  std::size_t held() const { return window_.notes.size(); }

  // Sets the hand up (mode, grip or wrist) on the notes so far; before the first frame.
  void start() {
    hand_picker_.emplace(window_, board_, hand_, options_);
    dirty_ = false;
  }
  bool started() const { return hand_picker_.has_value(); }
  PickingMode mode() const { return hand_picker_->mode(); }
  const PickingHand& picker() const { return *hand_picker_; }

  // Frame k (k / fps seconds; frames come in order): the pose (picking frame) and what the
  // pluck metric reads.
  void frame(std::size_t k, Pose& pose, RightHandFrame* out = nullptr) {
    now_ = static_cast<double>(k) / options_.fps;
    if (dirty_) {
      forget_before(now_ - history_, false);
      hand_picker_->replan(window_);
      dirty_ = false;
    }
    hand_picker_->frame(k, pose, out);
  }

private:
  struct Waiting {
    int id;
    Note note;
  };

  // A note with a tab joins the window; a pitch-only one waits under its live id.
  void add(const Note& n, int live_id) {
    if (n.has_tab())
      insert(n);
    else if (live_id >= 0 && waiting_.size() < capacity_)
      waiting_.push_back(Waiting{live_id, n});
    else
      ++dropped_;
  }

  // A live decision made final: a waiting pitch-only note takes its place, or leaves when it has
  // none (the fretting hand leaves it out too).
  void place(const LiveDecision& d) {
    const auto it = std::find_if(waiting_.begin(), waiting_.end(),
                                 [&](const Waiting& w) { return w.id == d.id; });
    if (it == waiting_.end()) return;
    Note n = it->note;
    waiting_.erase(it);
    if (d.string < 1) return;
    n.string = d.string;
    n.fret = d.fret;
    insert(n);
  }

  // Into the window by onset (after notes of the same onset), making room by forgetting the
  // notes that ended longest ago.
  void insert(const Note& n) {
    if (window_.notes.size() == capacity_) forget_before(now_ - history_, true);
    if (window_.notes.size() == capacity_) {
      ++dropped_;
      return;
    }
    const auto at =
        std::upper_bound(window_.notes.begin(), window_.notes.end(), n.onset,
                         [](double onset, const Note& other) { return onset < other.onset; });
    window_.notes.insert(at, n);
    dirty_ = true;
  }

  // Forgets leading notes that ended before t, as many as can go with the rest planning every
  // stroke from the one under way at now_ on as the whole window does: a plan starts afresh (its
  // first pick stroke goes down, the fingers' alternation starts anew), so an arbitrary cut could
  // turn strokes round mid-air; of two cuts a note apart one keeps the pick's alternation. At most
  // kCutsTried cuts are planned. `full`: the window has no room left, so without a cut that
  // keeps the strokes every note that ended before t goes.
  void forget_before(double t, bool full) {
    auto& notes = window_.notes;
    std::size_t over = 0;
    while (over < notes.size() && notes[over].onset + notes[over].duration < t) ++over;
    if (over == 0 || !hand_picker_) return;
    const PickingPlan whole = hand_picker_->plan_for(window_);
    Score rest;
    rest.tuning = window_.tuning;
    rest.tempo_map = window_.tempo_map;
    std::size_t cut = 0;
    for (std::size_t tried = 0; tried < kCutsTried && tried < over && cut == 0; ++tried) {
      rest.notes.assign(notes.begin() + static_cast<std::ptrdiff_t>(over - tried), notes.end());
      if (same_from(whole, hand_picker_->plan_for(rest), now_)) cut = over - tried;
    }
    if (cut == 0 && full) cut = over;
    if (cut == 0) return;
    notes.erase(notes.begin(), notes.begin() + static_cast<std::ptrdiff_t>(cut));
    dirty_ = true;
  }
  static constexpr std::size_t kCutsTried = 8;

  // Whether two plans have the same strokes from each element's stroke under way at t on.
  static bool same_from(const PickingPlan& a, const PickingPlan& b, double t) {
    for (int e = 0; e < kPickingElementCount; ++e) {
      const auto from = [t](const std::vector<Stroke>& list) {
        auto it = std::upper_bound(list.begin(), list.end(), t, [](double v, const Stroke& s) {
          return v < s.t_start - s.prepare;
        });
        return it == list.begin() ? it : it - 1;
      };
      const std::vector<Stroke>&sa = a.strokes[e], &sb = b.strokes[e];
      auto ia = from(sa), ib = from(sb);
      if (sa.end() - ia != sb.end() - ib) return false;
      for (; ia != sa.end(); ++ia, ++ib)
        if (!same_stroke(*ia, *ib)) return false;
    }
    return true;
  }
  static bool same_stroke(const Stroke& a, const Stroke& b) {
    return a.element == b.element && a.direction == b.direction && a.crossings == b.crossings &&
           a.cross_x == b.cross_x && a.cross_t == b.cross_t && a.speed_in == b.speed_in &&
           a.speed_out == b.speed_out && a.x_start == b.x_start && a.x_end == b.x_end &&
           a.t_start == b.t_start && a.t_end == b.t_end && a.prepare == b.prepare &&
           a.lift == b.lift && a.low_into_next == b.low_into_next && a.skipped == b.skipped;
  }

  const Fretboard& board_;
  const HandSkeleton& hand_;
  PickingOptions options_;
  std::size_t capacity_;
  double history_;
  Score window_;                 // sorted by onset
  std::vector<Waiting> waiting_; // pitch-only notes until their placement is final
  std::optional<PickingHand> hand_picker_;
  double now_ = 0;
  bool dirty_ = false;
  std::size_t dropped_ = 0;
};

} // namespace frethand
