// HandPool: many hands stepped together on a fixed pool of threads. Each hand is its own
// Synthesizer (notes, history, Workspace, IK state) over one shared, immutable Model, so a hand's
// frames do not depend on which thread steps it or on the other hands: they are the bits the same
// Synthesizer gives when stepped alone (tests/threads_test.cpp).
//
//   HandPool pool(model, board, hand, hands, threads);
//   pool.hand(i).schedule(...); pool.hand(i).start(...);   between steps, from the caller
//   pool.step();                                          every hand's next frame
//   pool.frame(i)                                         hand i's frame of that step
//
// The threads (threads - 1 of them; the caller of step() is the last) are created once, in the
// constructor, and joined in the destructor. step() allocates nothing and takes no lock while the
// workers are busy:
//   * start: the caller resets the work counter and publishes a new generation number (release);
//     workers waiting for it see it (acquire) and start;
//   * work: hands are handed out in chunks by one atomic counter (fetch_add), so a thread that
//     drew cheap hands (single notes) takes more while another works through chords;
//   * end: each thread adds one to a done counter (release) when the counter runs dry; the caller
//     waits until all have (acquire). These release/acquire pairs order every hand's state
//     between the thread that stepped it and the next one to touch it.
// Waiting is spin-then-wait: a waiting thread spins on the atomic (with a pause hint) for a few
// microseconds, then yields its core (std::this_thread::yield), and a worker that has had no step
// for about a millisecond sleeps on a condition variable, so an idle pool does not burn processor
// time. The mutex is taken only to fall asleep and, by step(), only when a worker is asleep.
#pragma once

#include <frethand/perform/synthesizer.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#if defined(__x86_64__) || defined(__i386__) || defined(_M_X64) || defined(_M_IX86)
#include <immintrin.h>
#endif

namespace frethand {

class HandPool {
public:
  // `hands` Synthesizers with `options`, stepped on `threads` threads (at least 1: the caller).
  HandPool(const Model& model, const Fretboard& board, const HandSkeleton& hand, std::size_t hands,
           int threads, const SynthesizerOptions& options = {})
      : threads_(std::max(1, threads)), frames_(hands, nullptr) {
    synths_.reserve(hands);
    for (std::size_t i = 0; i < hands; ++i)
      synths_.push_back(std::make_unique<Synthesizer>(model, board, hand, options));
    // About four chunks per thread and step: few atomic operations, still room to even out.
    chunk_ = std::max<std::size_t>(1, hands / (4 * static_cast<std::size_t>(threads_)));
    workers_.reserve(static_cast<std::size_t>(threads_ - 1));
    // Generation 0 is the one before the first step, whenever a worker starts running.
    try {
      for (int t = 1; t < threads_; ++t) workers_.emplace_back([this] { work(0); });
    } catch (...) { // no thread to be had: the ones started stop before the error goes on
      stop_workers();
      throw;
    }
  }

  HandPool(const HandPool&) = delete;
  HandPool& operator=(const HandPool&) = delete;

  ~HandPool() { stop_workers(); }

  std::size_t size() const { return synths_.size(); }
  int threads() const { return threads_; }

  // Hand i, to schedule notes, start or read its state; only between steps.
  Synthesizer& hand(std::size_t i) { return *synths_[i]; }
  const Synthesizer& hand(std::size_t i) const { return *synths_[i]; }

  // Hand i's frame of the latest step (valid until the next one); null before the first.
  const SynthFrame* frame(std::size_t i) const { return frames_[i]; }

  // Steps every hand once, on all threads; returns when every hand has its frame. Never
  // allocates or throws; call it from one thread at a time.
  void step() {
    next_.store(0, std::memory_order_relaxed);
    done_.store(0, std::memory_order_relaxed);
    publish();
    run_chunks();
    const int others = threads_ - 1;
    wait_until([&] { return done_.load(std::memory_order_acquire) == others; });
  }

private:
  // Spin this many rounds with a pause (some microseconds: a step of many hands ends within
  // that of the last chunk), then yield, so that a core shared with other work is handed over;
  // a worker sleeps after kSleepAfter of waiting.
  static constexpr int kSpins = 256;
  static constexpr std::chrono::microseconds kSleepAfter{1000};

  static void pause() {
#if defined(__x86_64__) || defined(__i386__) || defined(_M_X64) || defined(_M_IX86)
    _mm_pause();
#endif
  }
  template <class Ready> static void wait_until(Ready&& ready) {
    for (int spin = 0; !ready(); ++spin) {
      if (spin < kSpins)
        pause();
      else
        std::this_thread::yield();
    }
  }

  // A new generation: the workers start (or stop). The sleeper count is read after the
  // generation is stored (both sequentially consistent), so a worker that went to sleep before
  // it saw the new generation is woken.
  void publish() {
    generation_.fetch_add(1, std::memory_order_seq_cst);
    if (sleepers_.load(std::memory_order_seq_cst) > 0) {
      { const std::lock_guard<std::mutex> lock(mutex_); }
      wake_.notify_all();
    }
  }

  void stop_workers() {
    stop_.store(true, std::memory_order_relaxed);
    publish();
    for (std::thread& w : workers_) w.join();
  }

  void run_chunks() {
    const std::size_t n = synths_.size();
    for (;;) {
      const std::size_t first = next_.fetch_add(chunk_, std::memory_order_relaxed);
      if (first >= n) return;
      const std::size_t end = std::min(n, first + chunk_);
      for (std::size_t i = first; i < end; ++i) frames_[i] = &synths_[i]->step();
    }
  }

  void work(unsigned seen) {
    for (;;) {
      wait_for_generation(seen);
      seen = generation_.load(std::memory_order_acquire);
      if (stop_.load(std::memory_order_relaxed)) return;
      run_chunks();
      done_.fetch_add(1, std::memory_order_release);
    }
  }

  // Returns once the generation differs from `seen`: spinning, then yielding, then asleep.
  void wait_for_generation(unsigned seen) {
    const auto changed = [&] { return generation_.load(std::memory_order_acquire) != seen; };
    const auto since = std::chrono::steady_clock::now();
    for (int spin = 0; !changed(); ++spin) {
      if (spin < kSpins) {
        pause();
        continue;
      }
      if (std::chrono::steady_clock::now() - since < kSleepAfter) {
        std::this_thread::yield();
        continue;
      }
      std::unique_lock<std::mutex> lock(mutex_);
      sleepers_.fetch_add(1, std::memory_order_seq_cst);
      wake_.wait(lock, changed);
      sleepers_.fetch_sub(1, std::memory_order_relaxed);
      return;
    }
  }

  int threads_;
  std::vector<std::unique_ptr<Synthesizer>> synths_;
  std::vector<const SynthFrame*> frames_;
  std::size_t chunk_ = 1;
  std::vector<std::thread> workers_;
  // Written by the caller of step() and read by every worker: each on its own cache line.
  alignas(64) std::atomic<unsigned> generation_{0};
  alignas(64) std::atomic<std::size_t> next_{0};
  alignas(64) std::atomic<int> done_{0};
  alignas(64) std::atomic<int> sleepers_{0};
  std::atomic<bool> stop_{false};
  std::mutex mutex_;
  std::condition_variable wake_;
};

} // namespace frethand
