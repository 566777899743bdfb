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

  template <bool Fast>
  FRETHAND_FLATTEN static void step(int hp, const float* gi, const float* gh, const float*,
                                    float* c, float* h) noexcept {
    using namespace simd;
    auto pre = [&](int gate, int p) {
      return padd(pload<Packet>(gi + gate * hp + p), pload<Packet>(gh + gate * hp + p));
    };
    for (int p = 0; p < hp; p += kLanes) {
      const Packet i = sigmoid<Fast>(pre(0, p));
      const Packet f = sigmoid<Fast>(pre(1, p));
      const Packet g = tanh<Fast>(pre(2, p));
      const Packet o = sigmoid<Fast>(pre(3, p));
      const Packet cn = pmadd(f, pload<Packet>(c + p), pmul(i, g));
      pstore(c + p, cn);
      pstore(h + p, pmul(o, tanh<Fast>(cn)));
    }
  }
};

using Lstm = RecurrentStack<LstmCell>;

} // namespace frethand::nn
