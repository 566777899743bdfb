// Synthesizer: the streaming runtime. One hand's state over a shared, immutable Model (many
// hands share one model): scheduled notes, the N_m-frame pose history the network reads
// (paper §5.2), the goal look-ahead of N_g frames, and the IK refinement state (§5.5).
//
//   schedule(note) / schedule(score)   notes with absolute times (live input or a whole score),
//                                      frets from the nut (a capo's score: frets_from_nut())
//   start([initial pose])              history filled with the initial pose (§5.4)
//   step()                             the next frame: network forward -> clamp (Table 2)
//                                      -> IK refinement -> FK; no allocation, lock or exception;
//                                      SynthFrame::network reports a failed forward pass
//
// The history holds the refined poses (after IK refinement when it is on): the network continues
// from poses on the goals, which stay near the teacher's poses it was trained on. Measured on the
// Table 4 scales with an in-training Baseline, this halved the frame errors against feeding back
// the raw network output (see docs/evaluation.md for the shipped numbers). Frame k is at time
// k / fps; goal features of frame t + j for j = 0..N_g-1 come from the notes sounding then
// (goals.hpp), so other frame rates resample the goal track.
//
// The shown wrist is smoothed without lag. A network's consecutive outputs jitter (Notes Only maps
// each goal window to a pose on its own, the Baseline feeds its own output back), and the IK's
// wrist correction moves in steps where a goal is out of reach; both make a wrist jerk many times
// the teacher's. The notes are known ahead, so the synthesizer runs the network and the IK
// refinement `network_lead()` frames ahead of the frame shown and shows a centred Gaussian average
// of the refined wrist over the frames around it (SynthesizerOptions::wrist_smoothing); fingertips
// that hold or approach a goal are placed again, with that wrist, where the refinement put them.
//
// Live notes (schedule(note)) are fingered as they arrive by the planner's fixed-lag form
// (live_fingering.hpp): a note's finger and hand position may change while later notes arrive,
// until the step whose look-ahead first reaches its frames makes them final. The planner sees
// what follows a note only if it arrives early: live_lead() frames before its onset, the
// network's look-ahead plus SynthesizerOptions::live_planning.
#pragma once

#include <frethand/nn/model.hpp>
#include <frethand/perform/ik_refine.hpp>
#include <frethand/plan/goals.hpp>
#include <frethand/plan/live_fingering.hpp>

#include <algorithm>
#include <array>
#include <cstddef>
#include <limits>
#include <vector>

namespace frethand {

struct SynthesizerOptions {
  double fps = 60.0;
  bool ik = true; // IK refinement (--no-ik gives the paper's "before IK" numbers)
  // Standard deviation, in frames, of the centred average of the shown wrist (0: off). The network
  // and the refinement then run ceil(3 sigma) frames ahead of the frame shown.
  double wrist_smoothing = 3.0;
  // With IK: how far, in m, a lifted fingertip of the shown pose may hover above the metric's
  // contact band over the strings (the networks lift their free fingers 10 mm and more, a
  // guitarist a few mm; infinity: as the network lifts them). The history keeps the network's.
  double max_hover = 0.0015;
  std::size_t note_capacity = 4096; // notes scheduled and not yet over, at most
  IkRefineOptions refine;
  // Live notes: the planner's pending events and candidates, and how many seconds beyond the
  // network's look-ahead a note should arrive early so the planner sees what follows it (on the
  // test takes 1 s gives 92.6 % of the whole-piece fingerings, 0 s 87.3 %).
  LiveFingeringOptions live;
  double live_planning = 1.0;
};

// One synthesized frame, for engines: the kPoseSize-value pose, joint rotations relative to their
// parents, and fingertip pad centres (index..little), all in the fretboard frame.
struct SynthFrame {
  double time = 0;
  Pose pose{};         // after IK refinement (if on)
  Pose network_pose{}; // the clamped network output (wrist: after the centred average)
  std::array<Quat, kJointCount> local_rotation{};
  std::array<Vec3, kFingerCount> fingertip{};
  // The frame's goal set and the finger and hand position the planner gave its goals (goals.hpp).
  FretSet goals;
  GoalFingers goal_fingers;
  // The network's forward passes of this step (one, for the frame network_lead() ahead, after
  // the first). When one fails (a model whose output is not finite), its frame continues from
  // the previous pose (clamp and IK as usual) and this reports the failure.
  ForwardStatus network;
};

class Synthesizer {
public:
  Synthesizer(const Model& model, const Fretboard& board, const HandSkeleton& hand,
              const SynthesizerOptions& options = {})
      : model_(&model), board_(board), hand_(hand), limits_(limits_from(model)), opt_(options),
        workspace_(model, 1), refiner_(options.refine), shown_clearance_(options.refine.clear_neck),
        live_(live_options(options.live, board)) {
    const Architecture& a = model.architecture();
    ng_ = a.n_goal_frames;
    nm_ = a.n_motion_frames;
    if (opt_.wrist_smoothing > 0.0) lead_ = static_cast<int>(std::ceil(3.0 * opt_.wrist_smoothing));
    wrist_kernel_.assign(static_cast<std::size_t>(lead_) + 1, 1.0);
    for (int d = 1; d <= lead_; ++d)
      wrist_kernel_[static_cast<std::size_t>(d)] =
          std::exp(-0.5 * d * d / (opt_.wrist_smoothing * opt_.wrist_smoothing));
    ahead_.assign(2 * static_cast<std::size_t>(lead_) + 1, AheadFrame{});
    goals_.assign(static_cast<std::size_t>(ng_) * static_cast<std::size_t>(a.goal_features), 0.0f);
    lookahead_.assign(static_cast<std::size_t>(lead_ + std::max(ng_, opt_.refine.blend_frames + 1)),
                      FretSet{});
    lookahead_fingers_.assign(lookahead_.size(), GoalFingers{});
    wrist_.assign(static_cast<std::size_t>(std::max(nm_, 1)) * kWristDofs, 0.0f);
    fingers_.assign(static_cast<std::size_t>(std::max(nm_, 1)) * kFingerDofs, 0.0f);
    notes_.reserve(opt_.note_capacity);
  }

  const Model& model() const { return *model_; }
  const JointLimits& limits() const { return limits_; }
  double fps() const { return opt_.fps; }
  std::size_t frame_index() const { return frame_; }
  // How many frames ahead of the frame shown the network runs (wrist_smoothing).
  int network_lead() const { return lead_; }
  // The goal input of the latest step's network pass, for frame frame_index() - 1 +
  // network_lead(): [N_g, goal_features] (goals.hpp encodings).
  const std::vector<float>& goal_inputs() const { return goals_; }
  // How many frames before its onset a live note should be scheduled: the frames each step
  // reads ahead and live_planning.
  std::size_t live_lead() const {
    return lookahead_frames() +
           static_cast<std::size_t>(std::ceil(std::max(0.0, opt_.live_planning) * opt_.fps));
  }
  // The frames each step reads ahead, its own first (network_lead() + N_g, at least the
  // refinement's blend + 1): a live note's fingering is final once they reach it.
  std::size_t lookahead_frames() const { return lookahead_.size(); }

  // Schedules a note (absolute times in seconds) that the fingering planner (fingering.hpp) gave
  // `finger` (1..4; 0 thumb, played by the index; -1 none) and hand `position` (0 = unknown).
  // False when the note buffer is full or the note is not finite; notes that are over are
  // dropped as time goes on.
  bool schedule(const Note& n, int finger, int position) {
    return insert(n, finger, position, kPlanned);
  }
  // A live note: fingered by the live planner with the notes before it (the file's finger kept,
  // as plan_fingering keeps it), revised while later notes arrive until a step needs it; a
  // pitch-only note (no string, Note::pitch set) gets its string and fret from it too, on the
  // board's tuning. Notes may come in any order; one at or before a note already final gets the
  // cheapest fingering of its own. False as schedule(note, finger, position).
  bool schedule(const Note& n) {
    return schedule(n, [](const LiveDecision&) {});
  }
  // As schedule(note), passing `on_final(const LiveDecision&)` every decision this call makes
  // final (a note placed late, or an event pushed out of a full window): with step(on_final),
  // what a caller that follows the placements (the live picking hand) reads; last_live_id()
  // names the note.
  template <class OnFinal> bool schedule(const Note& n, OnFinal&& on_final) {
    last_live_id_ = -1;
    if (!pitch_only(n) && (!n.is_fretting_goal() || n.string < 1 || n.string > kMaxStrings))
      return schedule(n, -1, 0);
    const int id = next_live_id_;
    if (!insert(n, -1, 0, id)) return false;
    next_live_id_ = id == std::numeric_limits<int>::max() ? 0 : id + 1;
    last_live_id_ = id;
    const auto apply = [this](const LiveDecision& d) { apply_live(d); };
    live_.add(n, id, [&](const LiveDecision& d) {
      apply_live(d);
      on_final(d);
    });
    live_.for_each_pending(apply);
    return true;
  }
  // The id (LiveDecision::id) the latest schedule(note) gave its note; -1 when the live planner
  // did not take it (a note it needs not finger, such as an open string, or a full buffer).
  int last_live_id() const { return last_live_id_; }
  // Every note of a score, fingered by the planner over the whole piece (as the procedural
  // performer and the training takes are); returns how many could not be scheduled.
  std::size_t schedule(const Score& score) {
    const Fingering plan = plan_fingering(score);
    std::size_t rejected = 0;
    for (std::size_t i = 0; i < score.notes.size(); ++i)
      rejected += !schedule(score.notes[i], plan.finger_of_note[i], plan.position_of_note[i]);
    return rejected;
  }

  // Starts at frame 0 with the history filled with `initial` (paper §5.4: the initial pose
  // repeated N_m frames).
  void start(const Pose& initial) {
    frame_ = 0;
    computed_ = 0;
    position_ = 0;
    Pose p = initial;
    clamp_pose(p, limits_);
    for (int k = 0; k < nm_; ++k) write_history(k, p);
    start_ = AheadFrame{p, p, fingertips_of(p), {}};
    frame_out_.fingertip = start_.fingertip;
    refiner_.reset();
    shown_clearance_.reset();
  }

  // The next frame. Never allocates, locks or throws; the first step of a lead runs the network
  // and the refinement network_lead() + 1 times, every later step once.
  const SynthFrame& step() {
    return step([](const LiveDecision&) {});
  }
  // As step(), passing `on_final(const LiveDecision&)` each live decision it makes final.
  template <class OnFinal> const SynthFrame& step(OnFinal&& on_final) {
    const double t = static_cast<double>(frame_) / opt_.fps;
    live_.commit_before_frame(frame_ + lookahead_.size(), opt_.fps, [&](const LiveDecision& d) {
      apply_live(d);
      on_final(d);
    });
    drop_finished();
    fill_lookahead();
    frame_out_.network = ForwardStatus{};
    while (computed_ <= frame_ + static_cast<std::size_t>(lead_)) run_network(computed_++);

    const AheadFrame& now = ahead(frame_);
    frame_out_.time = t;
    frame_out_.network_pose = smoothed_wrist(now.network, &AheadFrame::network);
    frame_out_.goals = lookahead_[0];
    frame_out_.goal_fingers = lookahead_fingers_[0];
    Pose p = now.refined;
    if (lead_ > 0) p = smoothed_wrist(p, &AheadFrame::refined);
    if (opt_.ik && (lead_ > 0 || std::isfinite(opt_.max_hover))) {
      // The wrist moved a little: the fingertips on (or blending to) goals, and any the move put
      // into the neck, go back to where the refinement placed them, no higher over the strings
      // than max_hover above the contact band; where a finger still meets the neck's edge, the
      // wrist backs away as in the refinement.
      const double hover_ceiling = board_.string_height + opt_.refine.contact.contact_threshold +
                                   opt_.max_hover + hand_.pad_radius;
      const auto over_strings = [this](const Vec3& tip) {
        const FretCell cell = board_.nearest_cell(tip);
        return cell.string != 0 && cell.fret != 0;
      };
      const Pose smoothed = p;
      shown_clearance_.clear([&](const Vec3& clearance) {
        p = smoothed;
        for (int i = 0; i < 3; ++i) p[pose_index::wrist_position + i] += clearance[i];
        double deepest = 0;
        for (int f = 1; f <= kFingerCount; ++f) {
          bool place = now.placed[f - 1];
          Vec3 target = place ? now.fingertip[f - 1] : fingertip_position(hand_, p, f);
          if (target.y > hover_ceiling && over_strings(target)) {
            target.y = hover_ceiling;
            place = true;
          } else if (!place) {
            target = now.fingertip[f - 1];
          }
          double pen = finger_penetration(p, f, board_, hand_);
          if (place || pen >= 1e-4)
            pen = place_fingertip(hand_, board_, limits_, p, f, target, IkSearch::local);
          deepest = std::max(deepest, pen);
        }
        return deepest;
      });
      clamp_pose(p, limits_);
    }
    frame_out_.pose = p;
    const HandFrames frames = forward_kinematics(hand_, p);
    for (int j = 0; j < kJointCount; ++j)
      frame_out_.local_rotation[j] = matrix_to_quat(frames.local_rotation[j]);
    for (int f = 1; f <= kFingerCount; ++f)
      frame_out_.fingertip[f - 1] = frames.position[fingertip_joint(f)];
    ++frame_;
    return frame_out_;
  }

private:
  // A note's frames [first, end) (goals.hpp), computed once when it is scheduled; live_id names
  // a live note for the planner (kPlanned: the caller gave finger and position).
  struct ScheduledNote {
    double onset;
    std::size_t first, end;
    int string, fret, finger, position, live_id;
    bool placed_live; // a pitch-only note: string and fret are the live planner's (0: none yet)
  };
  static constexpr int kPlanned = -1;

  static bool pitch_only(const Note& n) {
    return !n.has_tab() && n.pitch >= 0 && !has(n.techniques, Technique::dead_note) &&
           !has(n.techniques, Technique::tapped);
  }
  // The live planner places pitch-only notes on this board's strings unless told otherwise.
  static LiveFingeringOptions live_options(LiveFingeringOptions o, const Fretboard& board) {
    if (o.tuning.empty()) o.tuning = board.tuning;
    return o;
  }

  // False when the buffer is full or the note is not finite; true without a goal to keep.
  bool insert(const Note& n, int finger, int position, int live_id) {
    if (!(std::isfinite(n.onset) && std::isfinite(n.duration)) || n.duration <= 0) return false;
    const bool placed_live = live_id != kPlanned && pitch_only(n);
    if (!placed_live && (!n.is_fretting_goal() || n.string < 1 || n.string > kMaxStrings))
      return true; // no goal
    if (notes_.size() >= opt_.note_capacity) return false;
    ScheduledNote s{n.onset,
                    first_frame_at(n.onset, opt_.fps),
                    end_frame_at(n.onset + n.duration, opt_.fps),
                    n.string,
                    n.fret,
                    finger,
                    position,
                    live_id,
                    placed_live};
    // Kept sorted by onset; live notes arrive in order, so this is an append.
    auto at = std::upper_bound(
        notes_.begin(), notes_.end(), s,
        [](const ScheduledNote& a, const ScheduledNote& b) { return a.onset < b.onset; });
    notes_.insert(at, s);
    return true;
  }

  // The planner's decision for a live note, still scheduled (its event's onset lies within
  // kSameOnset of its own).
  void apply_live(const LiveDecision& d) {
    auto it = std::lower_bound(notes_.begin(), notes_.end(), d.onset - 2 * kSameOnset,
                               [](const ScheduledNote& a, double t) { return a.onset < t; });
    for (; it != notes_.end() && it->onset <= d.onset + 2 * kSameOnset; ++it)
      if (it->live_id == d.id) {
        it->finger = d.finger;
        it->position = d.position;
        if (it->placed_live) it->string = d.string, it->fret = d.fret;
        return;
      }
  }

  // The model file's clamp limits, within hand.hpp's (the kinematics assume those; a file's
  // float32 copy of them would otherwise poke out by rounding).
  static JointLimits limits_from(const Model& m) {
    JointLimits l = table2_limits();
    if (m.lower().size() == kPoseSize && m.upper().size() == kPoseSize)
      for (int i = 0; i < kPoseSize; ++i) {
        l.lower[i] = std::max(l.lower[i], static_cast<double>(m.lower()[i]));
        l.upper[i] = std::min(l.upper[i], static_cast<double>(m.upper()[i]));
      }
    return l;
  }

  // Frame f of the look-ahead: the clamped network output, the refined pose (the history's) and
  // its fingertips, which of them the refinement placed on a goal.
  struct AheadFrame {
    Pose network{}, refined{};
    std::array<Vec3, kFingerCount> fingertip{};
    std::array<bool, kFingerCount> placed{};
  };

  std::array<Vec3, kFingerCount> fingertips_of(const Pose& p) const {
    const HandFrames frames = forward_kinematics(hand_, p);
    std::array<Vec3, kFingerCount> tips{};
    for (int f = 1; f <= kFingerCount; ++f) tips[f - 1] = frames.position[fingertip_joint(f)];
    return tips;
  }

  // Frame f >= frame_ (f - frame_ <= lead_) into ahead_: the network's pass (a failed pass
  // repeats the frame before), clamped, then refined on the goals of frame f and pushed to the
  // history.
  void run_network(std::size_t f) {
    encode_network_goals(static_cast<int>(f - frame_));
    Inputs in;
    in.goals = goals_.data();
    std::array<float, kFingertipCoords> tips{};
    const AheadFrame& before = f == 0 ? start_ : ahead(f - 1);
    if (model_->architecture().baseline()) {
      // Fingertips at t-1: those of the refined pose before (or start's).
      for (int k = 0; k < kFingerCount; ++k)
        for (int i = 0; i < 3; ++i) tips[k * 3 + i] = static_cast<float>(before.fingertip[k][i]);
      in.tips = tips.data();
      in.wrist = wrist_.data();
      in.fingers = fingers_.data();
    }
    std::array<float, kPoseSize> out{};
    AheadFrame& a = ahead_[f % ahead_.size()];
    a.network = before.refined;
    if (const ForwardStatus status = model_->forward(in, workspace_, out.data()))
      for (int i = 0; i < kPoseSize; ++i) a.network[i] = out[i];
    else
      frame_out_.network = status;
    clamp_pose(a.network, limits_);
    a.refined = a.network;
    const std::size_t k = f - frame_;
    if (opt_.ik)
      refiner_.refine(a.refined, lookahead_.data() + k, static_cast<int>(lookahead_.size() - k),
                      board_, hand_, limits_);
    clamp_pose(a.refined, limits_);
    a.fingertip = fingertips_of(a.refined);
    for (int finger = 1; finger <= kFingerCount; ++finger)
      a.placed[finger - 1] = opt_.ik && refiner_.holds_goal(finger);
    push_history(a.refined);
  }
  const AheadFrame& ahead(std::size_t f) const { return ahead_[f % ahead_.size()]; }

  // `p` (a pose of frame_) with its wrist averaged over `member` of frames frame_ - lead_ ..
  // frame_ + lead_ (before frame 0: frame 0's). An average of clamped poses stays within the
  // limits.
  Pose smoothed_wrist(Pose p, Pose AheadFrame::*member) const {
    std::array<double, kWristDofs> sum{};
    double total = 0;
    for (int d = -lead_; d <= lead_; ++d) {
      const std::ptrdiff_t f = std::max<std::ptrdiff_t>(0, static_cast<std::ptrdiff_t>(frame_) + d);
      const double w = wrist_kernel_[static_cast<std::size_t>(std::abs(d))];
      const Pose& q = ahead(static_cast<std::size_t>(f)).*member;
      for (int i = 0; i < kWristDofs; ++i) sum[static_cast<std::size_t>(i)] += w * q[i];
      total += w;
    }
    for (int i = 0; i < kWristDofs; ++i) p[i] = sum[static_cast<std::size_t>(i)] / total;
    return p;
  }

  void drop_finished() {
    // Notes are sorted by onset; the hand position is that of the latest one begun (goals.hpp).
    for (const ScheduledNote& n : notes_) {
      if (n.first > frame_) break;
      if (n.position > 0) position_ = n.position;
    }
    // Drop the leading run that is over (bounded by the buffer).
    std::size_t n = 0;
    while (n < notes_.size() && notes_[n].first <= frame_ && notes_[n].end <= frame_) ++n;
    if (n) notes_.erase(notes_.begin(), notes_.begin() + static_cast<std::ptrdiff_t>(n));
  }

  // Goal sets of frames t .. t + max(lead + N_g, blend + 1) - 1.
  void fill_lookahead() {
    const std::size_t frames = lookahead_.size();
    // Before the first note: the first note's hand position (goals.hpp).
    int upcoming = position_;
    for (std::size_t i = 0; upcoming == 0 && i < notes_.size(); ++i) upcoming = notes_[i].position;
    for (std::size_t k = 0; k < frames; ++k) {
      lookahead_[k] = FretSet{};
      lookahead_fingers_[k] = GoalFingers{};
      lookahead_fingers_[k].position = upcoming;
    }
    for (const ScheduledNote& n : notes_) {
      if (n.first >= frame_ + frames) break;
      for (std::size_t k = n.first > frame_ ? n.first - frame_ : 0; k < frames; ++k) {
        if (n.position > 0) lookahead_fingers_[k].position = n.position;
        if (frame_ + k < n.end && n.fret > 0) // not a pitch-only note unplaced or open
          add_fingered_goal(lookahead_[k], lookahead_fingers_[k], n.string, n.fret, n.finger);
      }
    }
  }

  // The network's goal features of frames t + offset .. t + offset + N_g - 1: the model's
  // goal_features per frame (the encoding's count for the shipped models; other widths, for layer
  // tests, get the encoding's first values or zeros after them).
  void encode_network_goals(int offset) {
    const auto width = static_cast<std::size_t>(model_->architecture().goal_features);
    std::array<float, kMaxGoalFeaturesPerFrame> frame{};
    for (int k = 0; k < ng_; ++k) {
      const auto at = static_cast<std::size_t>(offset + k);
      encode_goals(model_->architecture().goal_encoding, lookahead_[at], lookahead_fingers_[at],
                   board_, frame.data());
      float* out = goals_.data() + static_cast<std::size_t>(k) * width;
      for (std::size_t i = 0; i < width; ++i) out[i] = i < frame.size() ? frame[i] : 0.0f;
    }
  }

  void write_history(int k, const Pose& p) {
    for (int i = 0; i < kWristDofs; ++i)
      wrist_[static_cast<std::size_t>(k) * kWristDofs + i] = static_cast<float>(p[i]);
    for (int i = 0; i < kFingerDofs; ++i)
      fingers_[static_cast<std::size_t>(k) * kFingerDofs + i] =
          static_cast<float>(p[kWristDofs + i]);
  }
  // Oldest frame first (model.hpp): shift by one frame and append.
  void push_history(const Pose& p) {
    if (nm_ <= 0) return;
    std::copy(wrist_.begin() + kWristDofs, wrist_.end(), wrist_.begin());
    std::copy(fingers_.begin() + kFingerDofs, fingers_.end(), fingers_.begin());
    write_history(nm_ - 1, p);
  }

  const Model* model_;
  Fretboard board_;
  HandSkeleton hand_;
  JointLimits limits_;
  SynthesizerOptions opt_;
  Workspace workspace_;
  IkRefiner refiner_;
  NeckClearance shown_clearance_; // the shown pose's, after the wrist average
  int ng_ = 0, nm_ = 0;
  int lead_ = 0; // network_lead()
  std::vector<ScheduledNote> notes_;
  std::vector<float> goals_, wrist_, fingers_;
  std::vector<FretSet> lookahead_;
  std::vector<GoalFingers> lookahead_fingers_;
  std::vector<AheadFrame> ahead_;    // frames t - lead .. t + lead
  AheadFrame start_;                 // the pose start() was given, as frame -1
  std::vector<double> wrist_kernel_; // Gaussian weight of a frame d away, d = 0..lead
  std::size_t computed_ = 0;         // frames 0 .. computed_ - 1 have a network output
  int position_ = 0;                 // hand position of the latest note begun (fill_lookahead)
  LiveFingering live_;               // fingers the live notes
  int next_live_id_ = 0;
  int last_live_id_ = -1;
  SynthFrame frame_out_;
  std::size_t frame_ = 0;
};

} // namespace frethand
