// Many hands over one shared Model on several threads (model.hpp: the Model is immutable and
// shared, each Synthesizer owns its Workspace): every hand's frames must be bit-identical to the
// same hand played alone on one thread, on threads of our own and on a HandPool.
#include <frethand/io/reader.hpp>
#include <frethand/perform/hand_pool.hpp>
#include <frethand/perform/initial_pose.hpp>
#include <frethand/perform/synthesizer.hpp>

#include <doctest/doctest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <string>
#include <thread>
#include <utility>
#include <vector>

using namespace frethand;

namespace {

// Optimised builds play the rest of the piece from each hand's starting point; unoptimised ones
// (the sanitizer builds of CI: about 25 ms a frame under ThreadSanitizer) two seconds per hand.
#ifdef NDEBUG
constexpr double kSecondsPerHand = 0.0; // 0: to the end of the piece
#else
constexpr double kSecondsPerHand = 2.0;
#endif
constexpr int kHands = 8;
constexpr int kThreads = 4;

// Hand h plays the piece from its own starting point, so that no two hands show the same frames
// and frames leaking from one hand into another would be seen.
Score part_of(const Score& piece, double from) {
  Score part = piece;
  part.notes.clear();
  for (Note n : piece.notes) {
    if (n.onset < from) continue;
    n.onset -= from;
    part.notes.push_back(n);
  }
  part.sort_notes();
  return part;
}

struct Hand {
  Score score;
  std::size_t frames = 0;
};

// One hand (Baseline with IK refinement) from construction to its last frame.
class Player {
public:
  Player(const Model& model, const Hand& h)
      : synth_(model, board_, skeleton_, options()), frames_(h.frames) {
    rejected_ = synth_.schedule(h.score);
    synth_.start(initial_pose(h.score, board_, skeleton_));
  }
  std::size_t rejected() const { return rejected_; }
  bool done() const { return next_ == frames_.size(); }
  void step() { frames_[next_++] = synth_.step(); }
  std::vector<SynthFrame> frames() && { return std::move(frames_); }

private:
  static SynthesizerOptions options() {
    SynthesizerOptions opt;
    opt.ik = true;
    return opt;
  }
  Fretboard board_;
  HandSkeleton skeleton_ = HandSkeleton::from_hand_length();
  Synthesizer synth_;
  std::vector<SynthFrame> frames_;
  std::size_t rejected_ = 0, next_ = 0;
};

bool same_bits(const SynthFrame& a, const SynthFrame& b) {
  return std::memcmp(&a.time, &b.time, sizeof a.time) == 0 &&
         std::memcmp(a.pose.data(), b.pose.data(), sizeof a.pose) == 0 &&
         std::memcmp(a.network_pose.data(), b.network_pose.data(), sizeof a.network_pose) == 0 &&
         std::memcmp(a.local_rotation.data(), b.local_rotation.data(), sizeof a.local_rotation) ==
             0 &&
         std::memcmp(a.fingertip.data(), b.fingertip.data(), sizeof a.fingertip) == 0;
}

Model shipped_baseline() {
  nn::Result<Model> loaded =
      Model::load(std::string(FRETHAND_SOURCE_DIR) + "/weights_tool/models/baseline.fhm");
  REQUIRE_MESSAGE(loaded.ok(), loaded.error().message);
  Model model = std::move(loaded).value();
  REQUIRE(model.architecture().baseline()); // the network with a pose history and fingertips
  return model;
}

// `count` hands over demo.txt, their starting points spread over the first half of the piece.
std::vector<Hand> demo_hands(int count) {
  const Score piece = io::read_score(std::string(FRETHAND_SOURCE_DIR) + "/examples/tabs/demo.txt");
  REQUIRE(piece.notes.size() > 40);
  const double fps = SynthesizerOptions{}.fps;
  std::vector<Hand> hands(static_cast<std::size_t>(count));
  for (int h = 0; h < count; ++h) {
    Hand& hand = hands[static_cast<std::size_t>(h)];
    hand.score = part_of(piece, 0.5 * piece.end_time() * h / count);
    REQUIRE(hand.score.notes.size() > 10);
    const double seconds = kSecondsPerHand > 0 ? kSecondsPerHand : hand.score.end_time() + 1.0;
    hand.frames = static_cast<std::size_t>(seconds * fps);
  }
  return hands;
}

// Every hand alone, one after another on this thread.
std::vector<std::vector<SynthFrame>> play_alone(const Model& model,
                                                const std::vector<Hand>& hands) {
  std::vector<std::vector<SynthFrame>> alone;
  for (const Hand& h : hands) {
    Player p(model, h);
    REQUIRE(p.rejected() == 0);
    while (!p.done()) p.step();
    alone.push_back(std::move(p).frames());
  }
  return alone;
}

// Hand h of `together` shows the bits of hand h of `alone` on every frame; the hands move and
// differ from each other (so frames leaking between hands would be seen); returns the frames.
std::size_t check_identical(const std::vector<std::vector<SynthFrame>>& alone,
                            const std::vector<std::vector<SynthFrame>>& together) {
  REQUIRE(together.size() == alone.size());
  std::size_t frames = 0;
  for (std::size_t i = 0; i < alone.size(); ++i) {
    INFO("hand " << i);
    REQUIRE(together[i].size() == alone[i].size());
    std::size_t differ = 0, first = alone[i].size(), non_finite = 0;
    for (std::size_t k = 0; k < alone[i].size(); ++k) {
      if (!same_bits(alone[i][k], together[i][k])) {
        ++differ;
        first = std::min(first, k);
      }
      for (double v : alone[i][k].pose) non_finite += !std::isfinite(v);
    }
    INFO("first differing frame " << first);
    CHECK(differ == 0);
    CHECK(non_finite == 0);
    CHECK_FALSE(same_bits(alone[i].front(), alone[i].back()));
    if (i > 0) CHECK_FALSE(same_bits(alone[i].back(), alone[0][alone[i].size() - 1]));
    frames += alone[i].size();
  }
  return frames;
}

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

} // namespace

TEST_CASE("8 synthesizers on 4 threads over one shared Model: frames bit-identical to 1 thread") {
  const Model model = shipped_baseline();
  const std::vector<Hand> hands = demo_hands(kHands);

  // One thread, one hand after another.
  const Clock::time_point t0 = Clock::now();
  const std::vector<std::vector<SynthFrame>> alone = play_alone(model, hands);
  const double one_thread = seconds_since(t0);

  // Four threads, two hands each: every thread sets up its hands, they all start together, and
  // each thread steps its two hands in turn.
  const Clock::time_point t1 = Clock::now();
  std::vector<std::vector<SynthFrame>> together(kHands);
  std::atomic<int> waiting{kThreads};
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t)
    threads.emplace_back([&, t] {
      const auto a = static_cast<std::size_t>(t), b = static_cast<std::size_t>(t + kThreads);
      Player first(model, hands[a]), second(model, hands[b]);
      waiting.fetch_sub(1);
      while (waiting.load() > 0) std::this_thread::yield();
      while (!first.done() || !second.done()) {
        if (!first.done()) first.step();
        if (!second.done()) second.step();
      }
      together[a] = std::move(first).frames();
      together[b] = std::move(second).frames();
    });
  for (std::thread& th : threads) th.join();
  const double four_threads = seconds_since(t1);

  const std::size_t frames = check_identical(alone, together);
  MESSAGE(kHands << " hands on " << kThreads << " threads: " << frames
                 << " frames, every one bit-identical to the same hand alone (one thread "
                 << one_thread << " s, four threads " << four_threads << " s)");
}

TEST_CASE("HandPool: hands stepped on 1, 2 and 3 threads show the bits of each hand alone") {
  const Model model = shipped_baseline();
  // More hands than threads and not a multiple of the chunks, so that threads share the work
  // unevenly and a hand is stepped by different threads from step to step.
  constexpr int kPoolHands = 7;
  const std::vector<Hand> hands = demo_hands(kPoolHands);
  const std::vector<std::vector<SynthFrame>> alone = play_alone(model, hands);
  const Fretboard board;
  const HandSkeleton skeleton = HandSkeleton::from_hand_length();
  for (const int threads : {1, 2, 3}) {
    INFO(threads << " threads");
    SynthesizerOptions opt;
    opt.ik = true;
    HandPool pool(model, board, skeleton, hands.size(), threads, opt);
    REQUIRE(pool.size() == hands.size());
    REQUIRE(pool.threads() == threads);
    std::size_t longest = 0;
    for (std::size_t h = 0; h < hands.size(); ++h) {
      REQUIRE(pool.hand(h).schedule(hands[h].score) == 0);
      pool.hand(h).start(initial_pose(hands[h].score, board, skeleton));
      longest = std::max(longest, hands[h].frames);
    }
    // Every hand steps until the longest is done; the shorter ones' extra frames are not kept.
    std::vector<std::vector<SynthFrame>> pooled(hands.size());
    const Clock::time_point t0 = Clock::now();
    for (std::size_t k = 0; k < longest; ++k) {
      pool.step();
      for (std::size_t h = 0; h < hands.size(); ++h)
        if (k < hands[h].frames) pooled[h].push_back(*pool.frame(h));
    }
    const std::size_t frames = check_identical(alone, pooled);
    MESSAGE(hands.size() << " hands on a HandPool of " << threads << " threads: " << frames
                         << " frames bit-identical to each hand alone (" << seconds_since(t0)
                         << " s)");
  }
}

TEST_CASE("HandPool: an idle pool sleeps and wakes for the next step") {
  const Model model = shipped_baseline();
  const std::vector<Hand> hands = demo_hands(2);
  const Fretboard board;
  const HandSkeleton skeleton = HandSkeleton::from_hand_length();
  HandPool pool(model, board, skeleton, hands.size(), 2);
  for (std::size_t h = 0; h < hands.size(); ++h) {
    pool.hand(h).schedule(hands[h].score);
    pool.hand(h).start(initial_pose(hands[h].score, board, skeleton));
  }
  // Longer than the spin and yield phases: the worker is asleep when each step comes.
  for (int k = 0; k < 3; ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    pool.step();
    for (std::size_t h = 0; h < hands.size(); ++h) {
      REQUIRE(pool.frame(h) != nullptr);
      CHECK(pool.hand(h).frame_index() == static_cast<std::size_t>(k + 1));
    }
  }
}
