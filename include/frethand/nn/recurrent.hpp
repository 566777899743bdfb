#pragma once
// Multi-layer recurrent stack (PyTorch nn.GRU / nn.LSTM with batch_first, h0 = c0 = 0) over a
// fixed window of N frames: the wrist and finger history branches of the paper (§5.3).
//
// Speed (batch 1 is latency-bound: L layers x N dependent steps):
//  - the input projection of layer 0 for all N frames and B hands is one matrix product before
//    the time loop; only U h stays inside it;
//  - the layers run as a wavefront: at step s layer l processes frame s - l, so the L layer
//    steps of one wavefront step are independent and overlap in the out-of-order core
//    (N + L - 1 dependent steps instead of N L);
//  - gates are fused into one packed matrix per projection (rows gate * Hp + j).
#include "frethand/nn/dense.hpp"

#include <algorithm>
#include <cstring>
#include <utility>
#include <vector>

namespace frethand::nn {

// PyTorch parameters of one layer (row-major): weight_ih [G H, in], weight_hh [G H, H],
// bias_ih [G H], bias_hh [G H], G = Cell::gates.
struct RecurrentLayerWeights {
  const float* weight_ih;
  const float* weight_hh;
  const float* bias_ih;
  const float* bias_hh;
};

template <class Cell> class RecurrentStack {
public:
  static constexpr int gates = Cell::gates;

  RecurrentStack() = default;
  RecurrentStack(int input, int hidden, int steps, const std::vector<RecurrentLayerWeights>& w,
                 WeightStorage storage = WeightStorage::f32)
      : input_(input), hidden_(hidden), steps_(steps), hp_(simd::padded(hidden)),
        zeros_(static_cast<std::size_t>(hp_)) {
    Layout gate_rows = Layout::dense(hidden);
    for (int g = 1; g < gates; ++g) gate_rows = gate_rows.then(Layout::dense(hidden));
    for (std::size_t l = 0; l < w.size(); ++l) {
      const Layout in = l == 0 ? Layout::dense(input, false) : Layout::dense(hidden);
      ih_.emplace_back(w[l].weight_ih, w[l].bias_ih, gate_rows, in, storage);
      hh_.emplace_back(w[l].weight_hh, w[l].bias_hh, gate_rows, Layout::dense(hidden), storage);
    }
  }

  int layers() const { return static_cast<int>(ih_.size()); }
  int hidden() const { return hidden_; }
  int hidden_rows() const { return hp_; }
  int steps() const { return steps_; }
  int input() const { return input_; }
  std::size_t multiply_adds() const {
    const std::size_t g = gates * static_cast<std::size_t>(hidden_);
    return steps_ * (g * input_ + g * hidden_ + (layers() - 1) * g * 2 * hidden_);
  }
  std::size_t bytes() const {
    std::size_t n = 0;
    for (std::size_t l = 0; l < ih_.size(); ++l) n += ih_[l].bytes() + hh_[l].bytes();
    return n;
  }

  // Floats of workspace that forward needs for `batch` hands.
  std::size_t workspace_floats(int batch) const {
    const Offsets o = offsets(batch);
    return o.end;
  }

  // x: [batch, steps, input] row-major. Returns the top layer's output sequence; hand b's frame
  // t is at result + (b * steps + t) * hidden_rows() (PyTorch's flatten order t * H + j).
  const float* forward(const float* x, int batch, float* ws, bool fast) const noexcept {
    return run(x, batch, ws, fast);
  }
  // Two independent stacks (the wrist and finger branches) in lockstep: the out-of-order core
  // overlaps one stack's dependent steps with the other's. Returns both output sequences.
  static std::pair<const float*, const float*>
  forward_pair(const RecurrentStack& a, const float* xa, float* wa, const RecurrentStack& b,
               const float* xb, float* wb, int batch, bool fast) noexcept {
    a.start(xa, batch, wa);
    b.start(xb, batch, wb);
    for (int s = 0; s < std::max(a.wavefronts(), b.wavefronts()); ++s) {
      if (s < a.wavefronts()) a.wavefront(s, batch, wa, fast);
      if (s < b.wavefronts()) b.wavefront(s, batch, wb, fast);
    }
    return {a.output(batch, wa), b.output(batch, wb)};
  }
  // After forward: layer l's last hidden state / cell state (LSTM) of hand b (PyTorch h_n, c_n).
  const float* last_hidden(const float* ws, int batch, int l, int b) const noexcept {
    const Offsets o = offsets(batch);
    return ws + o.seq + static_cast<std::size_t>(l) * o.seq_size +
           (static_cast<std::size_t>(b) * steps_ + (steps_ - 1)) * hp_;
  }
  const float* last_cell(const float* ws, int batch, int l, int b) const noexcept {
    const Offsets o = offsets(batch);
    return ws + o.cell + (static_cast<std::size_t>(l) * batch + b) * hp_;
  }

private:
  struct Offsets {
    std::size_t gi0, seq, seq_size, gi, gh, cell, end;
  };
  Offsets offsets(int batch) const {
    const std::size_t b = static_cast<std::size_t>(batch),
                      gh = gates * static_cast<std::size_t>(hp_);
    const std::size_t l = static_cast<std::size_t>(layers());
    Offsets o{};
    o.gi0 = 0;
    o.seq = gh * steps_ * b;
    o.seq_size = static_cast<std::size_t>(hp_) * steps_ * b;
    o.gi = o.seq + l * o.seq_size;
    o.gh = o.gi + l * gh * b;
    o.cell = o.gh + l * gh * b;
    o.end = o.cell + (Cell::has_cell_state ? l * hp_ * b : 0);
    return o;
  }

  // Layer 0's input projection for every frame of every hand (column b * n + t), zero cells.
  void start(const float* x, int batch, float* ws) const noexcept {
    const Offsets o = offsets(batch);
    ih_[0].apply(x, input_, batch * steps_, ws + o.gi0, gates * hp_);
    if (Cell::has_cell_state) std::memset(ws + o.cell, 0, sizeof(float) * layers() * hp_ * batch);
  }

  // Wavefront step s: layer l processes frame s - l, for every layer that has one.
  void wavefront(int s, int batch, float* ws, bool fast) const noexcept {
    const Offsets o = offsets(batch);
    const int ghp = gates * hp_, n = steps_;
    const int ld_seq = n * hp_; // between hands at a fixed frame
    for (int l = 0; l < layers(); ++l) {
      const int t = s - l;
      if (t < 0 || t >= n) continue;
      float* seq = ws + o.seq + l * o.seq_size;
      const float* gi = ws + o.gi0 + static_cast<std::size_t>(t) * ghp;
      if constexpr (Cell::fusable) {
        if (batch == 1 && hp_ <= 4 * kernels().lanes) {
          Cell::fused(hp_ / kernels().lanes, fast, ih_[l],
                      l > 0 ? seq - o.seq_size + t * hp_ : nullptr, l == 0 ? gi : nullptr, hh_[l],
                      t > 0 ? seq + (t - 1) * hp_ : nullptr, seq + t * hp_);
          continue;
        }
      }
      int ld_gi = n * ghp;
      if (l > 0) {
        float* g = ws + o.gi + static_cast<std::size_t>(l) * ghp * batch;
        ih_[l].apply(seq - o.seq_size + t * hp_, ld_seq, batch, g, ghp);
        gi = g;
        ld_gi = ghp;
      }
      // At t = 0, h = 0: U h + b_hh is the bias, the same for every hand.
      const float* gh = hh_[l].b.data();
      const float* h_prev = zeros_.data();
      int ld_gh = 0, ld_h = 0;
      if (t > 0) {
        float* g = ws + o.gh + static_cast<std::size_t>(l) * ghp * batch;
        h_prev = seq + (t - 1) * hp_;
        ld_h = ld_seq;
        hh_[l].apply(h_prev, ld_h, batch, g, ghp);
        gh = g;
        ld_gh = ghp;
      }
      float* cell = ws + o.cell + static_cast<std::size_t>(l) * hp_ * batch;
      for (int b = 0; b < batch; ++b)
        Cell::step(fast, hp_, gi + b * ld_gi, gh + b * ld_gh, h_prev + b * ld_h, cell + b * hp_,
                   seq + t * hp_ + b * ld_seq);
    }
  }

  const float* output(int batch, const float* ws) const noexcept {
    const Offsets o = offsets(batch);
    return ws + o.seq + (layers() - 1) * o.seq_size;
  }
  int wavefronts() const { return steps_ + layers() - 1; }

  const float* run(const float* x, int batch, float* ws, bool fast) const noexcept {
    start(x, batch, ws);
    for (int s = 0; s < wavefronts(); ++s) wavefront(s, batch, ws, fast);
    return output(batch, ws);
  }

  int input_ = 0, hidden_ = 0, steps_ = 0, hp_ = 0;
  std::vector<PackedMatrix> ih_, hh_;
  AlignedFloats zeros_;
};

} // namespace frethand::nn
