#pragma once
// LSTM with PyTorch's exact semantics (nn.LSTM): gate order i, f, g, o; b_ih and b_hh separate:
//   i = sigmoid(W_ii x + b_ii + W_hi h + b_hi), f = sigmoid(...), g = tanh(...), o = sigmoid(...)
//   c' = f * c + i * g,  h' = o * tanh(c')
#include "frethand/nn/recurrent.hpp"

namespace frethand::nn {

struct LstmCell {
  static constexpr int gates = 4;
  static constexpr bool has_cell_state = true;
  static constexpr bool fusable = false;

  static void step(bool fast, int hp, const float* gi, const float* gh, const float*, float* c,
                   float* h) noexcept {
    kernels().lstm_step[fast](hp, gi, gh, c, h);
  }
};

using Lstm = RecurrentStack<LstmCell>;

} // namespace frethand::nn
