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

  // gi = W_ih x + b_ih, gh = W_hh h + b_hh, each 3 gate blocks of hp rows.
  template <bool Fast>
  static void step(int hp, const float* gi, const float* gh, const float* h_prev, float*,
                   float* h) noexcept {
    using namespace simd;
    for (int p = 0; p < hp; p += kLanes) {
      const Packet r = sigmoid<Fast>(padd(pload<Packet>(gi + p), pload<Packet>(gh + p)));
      const Packet z = sigmoid<Fast>(padd(pload<Packet>(gi + hp + p), pload<Packet>(gh + hp + p)));
      const Packet n =
          tanh<Fast>(pmadd(r, pload<Packet>(gh + 2 * hp + p), pload<Packet>(gi + 2 * hp + p)));
      pstore(h + p, pmadd(z, psub(pload<Packet>(h_prev + p), n), n));
    }
  }
};

using Gru = RecurrentStack<GruCell>;

} // namespace frethand::nn
