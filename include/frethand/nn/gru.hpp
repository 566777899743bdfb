#pragma once
// GRU with PyTorch's exact semantics (nn.GRU): gate order r, z, n; reset applied after the
// recurrent product ("reset-after"); b_ih and b_hh kept separate:
//   r = sigmoid(W_ir x + b_ir + W_hr h + b_hr)
//   z = sigmoid(W_iz x + b_iz + W_hz h + b_hz)
//   n = tanh(W_in x + b_in + r * (W_hn h + b_hn))
//   h' = (1 - z) * n + z * h            (computed as n + z * (h - n))
#include "frethand/nn/recurrent.hpp"

namespace frethand::nn {

struct GruCell {
  static constexpr int gates = 3;
  static constexpr bool has_cell_state = false;
  static constexpr bool fusable = true;

  // gi = W_ih x + b_ih, gh = W_hh h + b_hh, each 3 gate blocks of hp rows.
  static void step(bool fast, int hp, const float* gi, const float* gh, const float* h_prev, float*,
                   float* h) noexcept {
    kernels().gru_step[fast](hp, gi, gh, h_prev, h);
  }

  // One hand, pg packets per gate (1..4): both products and the gates stay in registers (no
  // round trip of W x and U h through memory). gi: layer 0's hoisted W_ih x + b_ih, or null to
  // compute W_ih x from x here. h_prev null: the first frame (h = 0).
  static void fused(int pg, bool fast, const PackedMatrix& ih, const float* x, const float* gi,
                    const PackedMatrix& hh, const float* h_prev, float* h) noexcept {
    if (ih.half.size())
      kernels().f16.gru_fused[pg - 1][fast](ih.view<std::uint16_t>(), x, gi,
                                            hh.view<std::uint16_t>(), h_prev, h);
    else
      kernels().f32.gru_fused[pg - 1][fast](ih.view<float>(), x, gi, hh.view<float>(), h_prev, h);
  }
};

using Gru = RecurrentStack<GruCell>;

} // namespace frethand::nn
